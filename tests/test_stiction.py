"""The stiction ambiguity ``h_bound``: what joint stiction can hide from a wrench estimate."""

from __future__ import annotations

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.estimation import stiction_bound


def test_the_bound_is_tight_over_the_friction_box(robots):
    """At rest, every friction torque in ±F_c maps through P = (S J Jᵀ Sᵀ)⁻¹ S J inside the
    bound, and the corner F_c sign(P_i) reaches it (to rounding)."""
    robot = robots["xarm7"]
    ctrl = ai.AdaptiveInteractionController(ai.Regressor(robot))
    q = robot.reference_posture + 0.3
    SJ = ctrl.wrench_jacobian(q)
    friction = np.asarray(robot.model.friction)
    bound = stiction_bound(SJ, friction, np.zeros(robot.nv), 0.01)
    P = np.linalg.solve(SJ @ SJ.T, SJ)
    rng = np.random.default_rng(0)
    for torque in rng.uniform(-1, 1, size=(200, robot.nv)) * friction:
        assert np.all(np.abs(P @ torque) <= bound * (1 + 1e-12))
    for i in range(len(bound)):
        np.testing.assert_allclose(P[i] @ (friction * np.sign(P[i])), bound[i], rtol=1e-12)


def test_a_sliding_joint_hides_nothing_and_no_friction_no_bound(robots):
    robot = robots["xarm7"]
    ctrl = ai.AdaptiveInteractionController(ai.Regressor(robot))
    SJ = ctrl.wrench_jacobian(robot.reference_posture + 0.3)
    friction = np.asarray(robot.model.friction)
    sliding = stiction_bound(SJ, friction, np.full(robot.nv, 1.0), 0.01)  # 100 v_c
    assert np.all(sliding == 0.0)  # 1 - tanh(100) rounds to 0: nothing hidden
    np.testing.assert_array_equal(stiction_bound(SJ, np.zeros(robot.nv), np.zeros(7), 0.01), 0)


def test_a_lost_rank_gives_an_infinite_bound():
    SJ = np.array([[1.0, 0.0], [2.0, 0.0]])
    assert np.all(np.isinf(stiction_bound(SJ, np.ones(2), np.zeros(2), 0.01)))


@pytest.mark.slow
def test_the_batch_is_the_steps_bound_and_infinite_where_one_loses_rank():
    """``stiction_bounds`` of N steps equals ``stiction_bound`` step by step (the same
    products and solves, to a few ulps of a batched BLAS); a step whose ``S J`` loses rank
    gets ``inf`` there and the others keep their bounds."""
    from adaptive_interaction.estimation.stiction import stiction_bounds

    rng = np.random.default_rng(3)
    jacobians = rng.normal(size=(5, 2, 3))
    frictions, velocities = np.abs(rng.normal(size=(5, 3))), 0.01 * rng.normal(size=(5, 3))
    each = np.array(
        [stiction_bound(*step, 0.01) for step in zip(jacobians, frictions, velocities, strict=True)]
    )
    np.testing.assert_allclose(
        stiction_bounds(jacobians, frictions, velocities, 0.01), each, rtol=1e-12
    )
    jacobians[2, 1] = jacobians[2, 0]  # rank 1
    batch = stiction_bounds(jacobians, frictions, velocities, 0.01)
    assert np.all(np.isinf(batch[2]))
    np.testing.assert_allclose(np.delete(batch, 2, axis=0), np.delete(each, 2, axis=0), rtol=1e-12)


def test_the_log_carries_the_bound_and_the_estimate_stays_inside(robots):
    """xarm7-table on the built-in plant: the normal estimate is within h_bound + 1 % of
    h_d of the true force at every step of the hold, and the bound is zero elsewhere than
    the estimated components."""
    scenario = ai.scenarios.get("xarm7-table")
    log = ai.simulate(scenario)
    n, h_d = scenario.task.contact.normal, scenario.task.desired_force
    hold = log.t > log.t[-1] - scenario.task.window
    error = np.abs((log.h_hat[hold, :3] - log.h[hold, :3]) @ n)
    bound = np.abs(log.h_bound[hold, :3]) @ np.abs(n)
    assert np.all(error <= bound + 0.01 * h_d)
    assert np.all(bound > 0) and np.all(log.h_bound[:, 3:] == 0.0)
