"""The online normal estimate and the path on the estimated tangent plane.

Tolerances: the filter's contraction ``tan ∠⁺ <= (1 − α) tan ∠`` is an inequality of the
law (round-off only); the friction removal is exact when the velocity is orthogonal to the
normal (1e-12); the path's velocity is its position's finite difference to O(dt) (the
pull's change within one period: ``κ dt`` relative).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.control import NormalEstimation, NormalEstimator
from adaptive_interaction.errors import InvalidArgument, NonFiniteValue, NotObservable
from adaptive_interaction.reference import TangentPlanePath

DOWN = np.array([0.0, 0.0, -1.0])
TILT = math.radians(15.0)
TRUE = np.array([math.sin(TILT), 0.0, -math.cos(TILT)])


def angle(a: np.ndarray, b: np.ndarray) -> float:
    return math.atan2(float(np.linalg.norm(np.cross(a, b))), float(a @ b))


def wrench(force: np.ndarray) -> np.ndarray:
    return np.concatenate([force, np.zeros(3)])


def test_converges_at_the_filter_rate() -> None:
    settings = NormalEstimation(prior=DOWN, time_constant=0.1, min_force=0.5)
    estimator = NormalEstimator(settings)
    dt = 1e-3
    alpha = dt / (settings.time_constant + dt)
    previous = math.tan(angle(estimator.normal, TRUE))
    for _ in range(1000):
        estimator.update(wrench(5.0 * TRUE), dt)
        now = math.tan(angle(estimator.normal, TRUE))
        assert now <= (1.0 - alpha) * previous * (1.0 + 1e-9)
        previous = now
        assert estimator.updated
    assert angle(estimator.normal, TRUE) < 1e-4  # 10 time constants: e^-10 of 15°
    assert estimator.contact_time == pytest.approx(1.0)


def test_no_contact_keeps_the_prior() -> None:
    """The documented fallback: below ``min_force`` along ``n̂`` the estimate is held."""
    estimator = NormalEstimator(NormalEstimation(prior=DOWN, min_force=0.5))
    for force in (0.4 * TRUE, np.zeros(3), -3.0 * TRUE):
        estimator.update(wrench(force), 1e-3)
        assert not estimator.updated
        np.testing.assert_array_equal(estimator.normal, DOWN)


def test_no_wrench_along_the_estimate_holds_it() -> None:
    """A force with no component along ``n̂`` (purely tangential) cannot be a normal."""
    estimator = NormalEstimator(NormalEstimation(prior=DOWN, min_force=0.1))
    estimator.update(wrench(np.array([4.0, 1.0, 0.0])), 1e-3)
    assert not estimator.updated
    np.testing.assert_array_equal(estimator.normal, DOWN)


def test_a_force_beyond_max_tilt_is_not_a_normal() -> None:
    settings = NormalEstimation(prior=DOWN, min_force=0.1, max_tilt=math.radians(30.0))
    estimator = NormalEstimator(settings)
    steep = np.array([math.sin(1.0), 0.0, -math.cos(1.0)])  # 57° from the prior
    estimator.update(wrench(5.0 * steep), 1e-3)
    assert not estimator.updated


def test_friction_is_removed_along_the_motion() -> None:
    """``f = f_n (n + μ v̂)`` with ``v ⊥ n``: with the velocity, ``n̂ → n``; without it,
    the estimate is biased by ``atan μ``, the cone's edge."""
    mu, f_n = 0.3, 5.0
    velocity = 0.05 * np.array([math.cos(TILT), 0.3, math.sin(TILT)])
    velocity -= (velocity @ TRUE) * TRUE
    force = f_n * (TRUE + mu * velocity / np.linalg.norm(velocity))
    with_velocity = NormalEstimator(NormalEstimation(prior=DOWN, time_constant=0.05))
    without = NormalEstimator(NormalEstimation(prior=DOWN, time_constant=0.05))
    for _ in range(2000):
        with_velocity.update(wrench(force), 1e-3, velocity)
        without.update(wrench(force), 1e-3)
    assert angle(with_velocity.normal, TRUE) < 1e-12
    assert angle(without.normal, TRUE) == pytest.approx(math.atan(mu), rel=1e-6)


def test_hold_without_motion() -> None:
    settings = NormalEstimation(prior=DOWN, hold_without_motion=True, min_speed=1e-3)
    estimator = NormalEstimator(settings)
    estimator.update(wrench(5.0 * TRUE), 1e-3, np.zeros(3))
    assert not estimator.updated
    estimator.update(wrench(5.0 * TRUE), 1e-3, np.array([0.0, 0.01, 0.0]))
    assert estimator.updated


def test_settings_are_validated() -> None:
    with pytest.raises(InvalidArgument, match="prior"):
        NormalEstimation(prior=(0.0, 0.0, 0.0))
    with pytest.raises(InvalidArgument, match="max_tilt"):
        NormalEstimation(prior=DOWN, max_tilt=2.0)
    with pytest.raises(InvalidArgument, match="time_constant"):
        NormalEstimation(prior=DOWN, time_constant=0.0)
    estimator = NormalEstimator(NormalEstimation(prior=DOWN))
    with pytest.raises(NonFiniteValue, match="h_hat"):
        estimator.update(np.array([np.nan, 0, 1, 0, 0, 0]), 1e-3)
    with pytest.raises(InvalidArgument, match="h_hat"):
        estimator.update(np.zeros(3), 1e-3)


def test_a_prior_outside_the_estimated_forces_is_refused() -> None:
    """The paper's planar arm estimates ``fx, fz``: a prior with a ``y`` part (pointing
    into the surface, as a prior must) has a component no estimated force sees."""
    scenario = ai.scenarios.get("paper").replace(
        normal_estimation=NormalEstimation(prior=(0.0, 0.6, -0.8))
    )
    with pytest.raises(NotObservable, match="do not contain the contact normal"):
        ai.simulate(scenario)


# ------------------------------------------------------------------ TangentPlanePath
def test_tangent_plane_path_fixed_point_and_consistency() -> None:
    """A straight path 15° off the estimated plane: the reference moves in the plane only,
    its velocity is its finite difference, and at rest ``x_d − p`` is along ``n̂``."""
    dt = 1e-3
    start, speed = np.array([0.3, 0.0, 0.2]), np.array([0.05, 0.02, 0.0])
    path = TangentPlanePath(pull_rate=2.0)
    path.reset(start, TRUE)
    positions, velocities = [], []
    for k in range(6000):
        t = min(k * dt, 2.0)
        moving = k * dt < 2.0
        p = start + t * speed
        x_d, v, _ = path.reference(
            (p, speed if moving else np.zeros(3), np.zeros(3)), TRUE, (0.0, 0.0, 0.0), dt
        )
        positions.append(x_d)
        velocities.append(v)
    positions, velocities = np.array(positions), np.array(velocities)
    np.testing.assert_allclose(
        (positions - start) @ TRUE, 0.0, atol=1e-13
    )  # round-off over 6000 steps
    difference = np.diff(positions, axis=0) / dt
    np.testing.assert_allclose(difference[100:1900], velocities[101:1901], atol=2.0 * dt * 0.06)
    offset = start + 2.0 * speed - positions[-1]
    assert np.linalg.norm(offset - (offset @ TRUE) * TRUE) < 1e-3 * np.linalg.norm(offset)


def test_a_new_estimate_does_not_move_the_reference() -> None:
    path = TangentPlanePath()
    start = np.array([0.3, 0.0, 0.2])
    path.reset(start, DOWN, 0.004)
    still = (start, np.zeros(3), np.zeros(3))
    before, _, _ = path.reference(still, DOWN, (0.004, 0.0, 0.0), 1e-3)
    after, _, _ = path.reference(still, TRUE, (0.004, 0.0, 0.0), 1e-3)
    # Only the pull moves it: κ dt times the lever (4 mm) times the turn (15°).
    assert np.linalg.norm(after - before) <= 2.0 * 1e-3 * 0.004 * TILT
