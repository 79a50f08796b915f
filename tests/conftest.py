"""Shared fixtures: robots are loaded once per session (URDF parsing is the slow part)."""

from __future__ import annotations

import sys
import tracemalloc
from collections.abc import Callable

import numpy as np
import pinocchio as pin
import pytest

import adaptive_interaction as ai

#: Every robot the library names (bundled and example-robot-data).
ROBOT_NAMES = ai.robot_names()


@pytest.fixture(scope="session")
def robots() -> dict[str, ai.Robot]:
    return {name: ai.load_robot(name) for name in ROBOT_NAMES}


@pytest.fixture(scope="session")
def paper_robot(robots: dict[str, ai.Robot]) -> ai.Robot:
    return robots["paper_2dof"]


def random_state(robot: ai.Robot, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    """A random configuration within the joint limits and random velocity-like vectors."""
    model = robot.model
    lower = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -np.pi)
    upper = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, np.pi)
    model_copy = model.copy()
    model_copy.lowerPositionLimit = np.maximum(lower, -np.pi)
    model_copy.upperPositionLimit = np.minimum(upper, np.pi)
    pin.seed(int(rng.integers(2**31)))
    q = pin.randomConfiguration(model_copy)
    dq, dq_r, ddq_r = rng.normal(size=(3, model.nv))
    return q, dq, dq_r, ddq_r


#: Steps run before tracing an allocation test. NumPy's and the bindings' first calls fill
#: internal caches (ufunc loops, dtype and buffer caches) that stay alive: run alone, a
#: test that traced the first 50 steps saw 2800 B left over (its bound is 2048 B); after
#: 100 warm-up steps nothing is left, whatever ran before.
ALLOCATION_WARM_UP = 100


def traced_allocation(step: Callable[[int], object], steps: int = 50) -> tuple[int, int]:
    """``(current, peak)`` bytes traced by ``tracemalloc`` over ``steps`` calls of
    ``step(k)``, after :data:`ALLOCATION_WARM_UP` untraced calls. Skips under a line tracer
    (coverage), which allocates on traced lines."""
    if sys.gettrace() is not None:
        pytest.skip("a line tracer (coverage) allocates per traced line")
    for k in range(ALLOCATION_WARM_UP):
        step(k)
    tracemalloc.start()
    try:
        for k in range(steps):
            step(k)
        current, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    return current, peak


@pytest.fixture(scope="session")
def paper_regressor(paper_robot: ai.Robot) -> ai.Regressor:
    """The paper arm's regressor (no friction columns: its URDF has none)."""
    return ai.Regressor(paper_robot)


@pytest.fixture(scope="session", autouse=True)
def motion_cache_folder(tmp_path_factory: pytest.TempPathFactory):
    """Designed motions are cached in a folder of the test session, not the user's home:
    no test reads a motion another session designed."""
    import os

    from adaptive_interaction.scenarios.motion_cache import CACHE_VARIABLE

    previous = os.environ.get(CACHE_VARIABLE)
    os.environ[CACHE_VARIABLE] = str(tmp_path_factory.mktemp("motions"))
    yield
    if previous is None:
        os.environ.pop(CACHE_VARIABLE, None)
    else:
        os.environ[CACHE_VARIABLE] = previous
