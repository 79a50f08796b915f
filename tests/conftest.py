"""Shared fixtures: robots are loaded once per session (URDF parsing is the slow part)."""

from __future__ import annotations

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
