"""Optimal exciting motions: the optimiser, and the cached motions of the two-phase scenarios."""

from __future__ import annotations

import math

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.reference import (
    ExcitationLimits,
    excitation_quality,
    fourier_trajectory,
    limit_margins,
    optimal_exciting_trajectory,
)
from adaptive_interaction.reference.optimal_exciting import CHECK_SAMPLES
from adaptive_interaction.scenarios.excitation_cache import (
    CACHED_SCENARIOS,
    cached_trajectory,
    load_record,
    surface_of,
)
from adaptive_interaction.scenarios.excitation_design import random_motion_scenario


def test_fourier_trajectory_is_the_sine_cosine_series() -> None:
    a = np.array([[0.1, -0.05], [0.02, 0.03]])
    b = np.array([[0.0, 0.04], [-0.06, 0.01]])
    trajectory = fourier_trajectory(np.array([0.3, -0.2]), a, b, 1.3, 7.0)
    t = 2.1
    window = math.sin(math.pi * t / 7.0) ** 4
    k = np.array([1.0, 2.0])
    series = np.sum(a * np.sin(1.3 * k * t) + b * np.cos(1.3 * k * t), axis=1)
    q, _, _ = trajectory.sample(t)
    np.testing.assert_allclose(q, [0.3, -0.2] + window * series, rtol=0, atol=1e-15)


def test_optimiser_meets_the_limits_and_beats_its_start() -> None:
    scenario = ai.scenarios.get("paper-adaptive")
    robot = scenario.robot
    surface = surface_of(scenario)
    limits = ExcitationLimits()
    trajectory, quality = optimal_exciting_trajectory(
        robot,
        scenario.identification.free_motion.posture,
        6.0,
        harmonics=2,
        surface=surface,
        starts=3,
        max_iterations=15,
        samples=60,
    )
    margins = limit_margins(robot, trajectory, limits, surface, CHECK_SAMPLES)
    assert all(np.all(m >= 0.0) for m in margins.values()), margins
    base = ai.Regressor(robot, base=True)
    assert quality == excitation_quality(base, trajectory)
    # The random motion of the same length, the same harmonics, scaled into the same limits
    # (what the search starts from) is worse conditioned.
    random = ai.reference.ExcitingTrajectory.random(
        scenario.identification.free_motion.posture, 6.0, 0.2, 1.0, 2
    )
    assert np.all(limit_margins(robot, random, limits, surface)["clearance"] >= 0.0)
    assert quality.condition < excitation_quality(base, random).condition


@pytest.mark.parametrize("name", CACHED_SCENARIOS)
def test_cached_motion_fits_todays_model_and_limits(name: str) -> None:
    record = load_record(name)
    scenario = ai.scenarios.get(name)
    robot = scenario.robot
    # The cache is for today's posture: regenerate it (module docstring) if this fails.
    np.testing.assert_allclose(
        record["posture"], scenario.identification.free_motion.posture, atol=1e-9
    )
    assert record["duration"] <= 15.0  # issue #16: at most 15 s of identification motion
    trajectory = cached_trajectory(name, None if robot.nq == robot.nv else robot.model)
    limits = ExcitationLimits(**record["limits"])
    margins = limit_margins(robot, trajectory, limits, surface_of(scenario), CHECK_SAMPLES)
    assert all(np.all(m >= 0.0) for m in margins.values()), margins
    quality = excitation_quality(ai.Regressor(robot, base=True), trajectory)
    # Same samples, same model: the reported numbers come back to rounding (eigvalsh of a
    # matrix with unit diagonal, condition up to 1e5: relative 1e-9 leaves a wide margin).
    assert quality.condition == pytest.approx(record["condition"], rel=1e-7)
    assert quality.smallest_eigenvalue == pytest.approx(record["smallest_eigenvalue"], rel=1e-7)
    # Better conditioned than the random motion it replaces (4-8 times as long), and
    # within the bounds that motion does not all meet (docs/estimation.md has the numbers).
    assert record["condition"] < record["random_condition"]
    assert record["smallest_eigenvalue"] > record["random_smallest_eigenvalue"]


@pytest.mark.parametrize("name", CACHED_SCENARIOS)
def test_the_random_motion_each_cached_one_replaced(name: str) -> None:
    """``random_motion_scenario`` gives the scenario the cache was optimised from: the
    registered one's posture and surface, and the random motion the record compares with."""
    record = load_record(name)
    random = random_motion_scenario(name)
    registered = ai.scenarios.get(name)
    assert random.identification.free_motion.duration == record["random_duration"] > 15.0
    # The cache holds the posture the IK found where the record was made; here the same
    # Newton iteration runs on this machine's BLAS kernel. It stops at a residual < 1e-11 m,
    # so two runs agree to rounding, not bit for bit (3.3e-16 rad measured across kernels):
    # 1e-12 rad is far below any posture another start or surface would give.
    np.testing.assert_allclose(
        random.identification.free_motion.posture,
        registered.identification.free_motion.posture,
        rtol=0.0,
        atol=1e-12,
    )
    assert surface_of(random)[0].tolist() == surface_of(registered)[0].tolist()
    assert random.estimation.parametrization == "euclidean" and not random.identification.batch_fit


def test_random_motion_scenario_names_the_argument() -> None:
    with pytest.raises(ai.errors.InvalidArgument, match="name"):
        random_motion_scenario("paper")
