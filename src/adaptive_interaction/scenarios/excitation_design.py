"""Regenerate the cached optimal exciting motions (:mod:`.excitation_cache`).

For each registered two-phase scenario, the random-motion scenario it starts from gives the
posture, the surface and the random motion to compare with; the optimiser
(:func:`~adaptive_interaction.reference.optimal_exciting_trajectory`) takes about a minute
per arm. Run as::

    python -m adaptive_interaction.scenarios.excitation_design [SCENARIO ...]
"""

from __future__ import annotations

import dataclasses
import json
import sys
from typing import Any

import numpy as np

from ..dynamics.regressor import Regressor
from ..errors import InvalidArgument
from ..reference import ExcitingTrajectory
from ..reference.optimal_exciting import (
    CHECK_SAMPLES,
    ExcitationLimits,
    excitation_quality,
    limit_margins,
    optimal_exciting_trajectory,
)
from ..robot import load_robot
from ..simulation import Scenario
from .excitation_cache import (
    CACHED_SCENARIOS,
    OPTIMAL_BASE_FREQUENCY,
    OPTIMAL_DURATION,
    OPTIMAL_HARMONICS,
    cache_path,
    data_dir,
    surface_of,
)
from .paper import paper_identification_random
from .table_identification import table_identification_scenario


def random_motion_scenario(name: str) -> Scenario:
    """The random-motion scenario the registered two-phase scenario ``name`` starts from
    (its posture, surface and the random motion the optimised one is compared with)."""
    if name not in CACHED_SCENARIOS:
        raise InvalidArgument("name", f"a scenario with a cached motion {CACHED_SCENARIOS}", name)
    if name == "paper-adaptive":
        return paper_identification_random()
    return table_identification_scenario(load_robot(name.removesuffix("-table-adaptive")))


def optimise(name: str, seed: int = 0) -> dict[str, Any]:
    """Optimise the identification motion of scenario ``name`` about its posture today."""
    scenario = random_motion_scenario(name)
    free = scenario.identification.free_motion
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
