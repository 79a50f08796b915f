"""Cached optimal exciting motions of the two-phase scenarios (one JSON file per scenario).

Optimising a motion (:func:`~adaptive_interaction.reference.optimal_exciting_trajectory`)
takes a minute per arm, so the result is stored in the package (``scenarios/data/``, in the
wheel) and a scenario only reads it. Regenerate after a change of a model, a posture or the
limits with (:mod:`.excitation_design`)::

    python -m adaptive_interaction.scenarios.excitation_design [SCENARIO ...]

Each file holds the posture, the Fourier coefficients (``sine``, ``cosine``, (nv, K)), the
base frequency [rad/s] and window [s], the limits and surface used, and the reported quality
of the optimised motion and of the random motion it replaces (condition number and smallest
eigenvalue of the normalised base information matrix); ``tests/test_optimal_exciting.py``
checks the stored motion still meets the limits and gives the stored numbers.
"""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InvalidArgument
from ..reference import ExcitingTrajectory
from ..reference.optimal_exciting import (
    fourier_trajectory,
)
from ..simulation import Scenario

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
    return np.asarray(scenario.task.contact.point, float), np.asarray(
        scenario.task.contact.normal, float
    )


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
