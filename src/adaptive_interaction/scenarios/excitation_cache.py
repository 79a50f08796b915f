"""Cached optimal exciting motions of the two-phase scenarios (one JSON file per scenario).

Optimising a motion (:func:`~adaptive_interaction.reference.optimal_exciting_trajectory`)
takes a minute per arm, so the result is stored in the package (``scenarios/data/``, in the
wheel) and a scenario only reads it. Regenerate after a change of a model, a posture or the
limits with::

    python -m adaptive_interaction.scenarios.excitation_cache [SCENARIO ...]

Each file holds the posture, the Fourier coefficients (``sine``, ``cosine``, (nv, K)), the
base frequency [rad/s] and window [s], the limits and surface used, and the reported quality
of the optimised motion and of the random motion it replaces (condition number and smallest
eigenvalue of the normalised base information matrix); ``tests/test_optimal_exciting.py``
checks the stored motion still meets the limits and gives the stored numbers.
"""

from __future__ import annotations

import dataclasses
import json
import sys
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ..dynamics.regressor import Regressor
from ..errors import InvalidArgument
from ..reference import ExcitingTrajectory
from ..reference.optimal_exciting import (
    CHECK_SAMPLES,
    ExcitationLimits,
    excitation_quality,
    fourier_trajectory,
    limit_margins,
    optimal_exciting_trajectory,
)
from ..simulation import Scenario
from .registry import get

#: The two-phase scenarios whose motion is cached.
CACHED_SCENARIOS = (
    "paper-adaptive",
    "panda-table-adaptive",
    "ur5-table-adaptive",
    "kinova-table-adaptive",
    "xarm7-table-adaptive",
)
#: Length of the optimised identification motion [s] (issue #16: at most 15 s).
OPTIMAL_DURATION = 15.0
#: Harmonics per joint and base frequency ``ω_f = 2 · 2π / T`` [rad/s] (two periods in the
#: window, harmonics up to 4 ω_f = 3.4 rad/s: inside the tracking bandwidth Λ = 10 /s).
OPTIMAL_HARMONICS = 4
OPTIMAL_BASE_FREQUENCY = 4.0 * np.pi / OPTIMAL_DURATION


def data_dir() -> Path:
    """Where the cached files live (inside the installed package)."""
    return Path(str(resources.files("adaptive_interaction") / "scenarios" / "data"))


def cache_path(name: str) -> Path:
    """The cache file of scenario ``name``."""
    return data_dir() / f"excitation-{name}.json"


def surface_of(scenario: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """``(point, normal)`` of the scenario's contact plane (normal into the surface)."""
    return np.asarray(scenario.contact.point, float), np.asarray(scenario.contact.normal, float)


def optimise(name: str, seed: int = 0) -> dict[str, Any]:
    """Optimise the identification motion of scenario ``name`` about its posture today."""
    scenario = get(name)
    free = scenario.free_motion
    if not isinstance(free, ExcitingTrajectory):
        raise InvalidArgument("name", "a scenario with an exciting free motion", name)
    robot = scenario.robot
    limits = ExcitationLimits()
    surface = surface_of(scenario)
    trajectory, quality = optimal_exciting_trajectory(
        robot,
        free.posture,
        OPTIMAL_DURATION,
        harmonics=OPTIMAL_HARMONICS,
        base_frequency=OPTIMAL_BASE_FREQUENCY,
        limits=limits,
        surface=surface,
        seed=seed,
    )
    random = excitation_quality(Regressor(robot, base=True), free)
    random_margins = limit_margins(robot, free, limits, surface, CHECK_SAMPLES)
    phases = trajectory.phases
    return {
        "scenario": name,
        "robot": robot.name,
        "posture": free.posture.tolist(),
        "sine": (trajectory.amplitudes * np.cos(phases)).tolist(),
        "cosine": (trajectory.amplitudes * np.sin(phases)).tolist(),
        "base_frequency": OPTIMAL_BASE_FREQUENCY,
        "duration": OPTIMAL_DURATION,
        "limits": dataclasses.asdict(limits),
        "surface": [surface[0].tolist(), surface[1].tolist()],
        "condition": quality.condition,
        "smallest_eigenvalue": quality.smallest_eigenvalue,
        "n_base": quality.n_base,
        "random_duration": free.duration,
        "random_condition": random.condition,
        "random_smallest_eigenvalue": random.smallest_eigenvalue,
        "random_worst_margins": {k: float(np.min(v)) for k, v in random_margins.items()},
        "seed": seed,
    }


def load_record(name: str) -> dict[str, Any]:
    """The cached record of scenario ``name`` (see the module docstring)."""
    path = cache_path(name)
    if not path.is_file():
        raise InvalidArgument("name", f"a scenario with a cached motion {CACHED_SCENARIOS}", name)
    record: dict[str, Any] = json.loads(path.read_text())
    return record


def cached_trajectory(name: str, model: Any = None) -> ExcitingTrajectory:
    """The cached optimal motion of scenario ``name`` (``model`` when ``nq != nv``)."""
    record = load_record(name)
    return fourier_trajectory(
        record["posture"],
        record["sine"],
        record["cosine"],
        record["base_frequency"],
        record["duration"],
        model,
    )


def main(argv: list[str] | None = None) -> int:
    """Regenerate the cache files of the given scenarios (default all)."""
    names = (argv if argv is not None else sys.argv[1:]) or list(CACHED_SCENARIOS)
    data_dir().mkdir(parents=True, exist_ok=True)
    for name in names:
        record = optimise(name)
        cache_path(name).write_text(json.dumps(record, indent=1) + "\n")
        print(
            f"{name}: condition {record['condition']:.4g}"
            f" (random {record['random_condition']:.4g}),"
            f" smallest eigenvalue {record['smallest_eigenvalue']:.3g}"
            f" (random {record['random_smallest_eigenvalue']:.3g})"
        )
    return 0


if __name__ == "__main__":  # pragma: no cover - the regeneration script
    raise SystemExit(main())
