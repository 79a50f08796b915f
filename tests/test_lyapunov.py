"""Closed-loop check of the stability proof: V of (9) and (16) decreases as (10) says.

On the exact model, with the estimates that act during a control step, the discrete run
must reproduce ``ΔV ≈ −dt σᵀ (K_D + F) σ`` step by step. The mismatch is the integration
error of a first-order (zero-order-hold, Euler-updated) scheme: measured 3.4 % of the largest
decrease at dt = 1 ms and 0.34 % at 0.1 ms, i.e. linear in dt. At dt = 0.1 ms we allow 1 %.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import adaptive_interaction as ai

DT = 1e-4
DURATION = 1.5
RELATIVE_TOLERANCE = 0.01


class ConstantWrenchPlant(ai.simulation.PinocchioPlant):
    """The plant (1) with a constant wrench ``h`` exerted at the tip (a test double)."""

    def __init__(self, robot: ai.Robot, wrench: np.ndarray) -> None:
        super().__init__(robot, None)
        self.wrench = wrench

    def acceleration(self, q, dq, tau):
        J = pin.computeFrameJacobian(
            self.model, self.data, q, self.robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED
        )
        return super().acceleration(q, dq, tau - self.wrench @ J)


def lyapunov_run(robot, ctrl, plant, true_parameters, true_wrench, weights):
    model, data = robot.model, robot.model.createData()
    rows = [ai.robot.WRENCH_COMPONENTS.index(c) for c in ctrl.wrench]
    trajectory = ai.reference.ExcitingTrajectory.random(
        robot.reference_posture if robot.nv > 2 else np.array([0.3, -1.2]),
        DURATION,
        amplitude=0.4,
        base_frequency=3.0,
        seed=1,
    )
    q0 = trajectory.sample(0.0)[0]
    plant.reset(q0 + 0.02)
    k_pi, k_h, k_d = weights
    values, predicted = [], []
    for k in range(round(DURATION / DT)):
        q_d, dq_d, ddq_d = trajectory.sample(k * DT)
        q, dq = plant.q, plant.dq
        tau = ctrl.step(q, dq, q_d, dq_d, ddq_d, DT).copy()
        sigma = ctrl.sigma
        B = pin.crba(model, data, q)
        B = np.triu(B) + np.triu(B, 1).T
        theta_error = ctrl.theta_hat - true_parameters
        wrench_error = ctrl.h_hat[rows] - true_wrench[rows]
        values.append(
            0.5 * sigma @ B @ sigma
            + 0.5 * theta_error @ (k_pi * theta_error)
            + 0.5 * wrench_error @ (k_h * wrench_error)
        )
        predicted.append(-DT * sigma @ ((k_d + model.damping) * sigma))
        plant.step(tau, DT)
    return np.array(values), np.array(predicted)


def test_free_motion_law_8_decreases_v(paper_robot):
    """Eq. (9)–(10): all of π̂_a adapts from a wrong start; the true wrench is zero."""
    reg = ai.Regressor(paper_robot)
    truth = reg.true_parameters()
    rng = np.random.default_rng(0)
    gains = ai.Gains(k_d=10.0, lam=10.0, k_pi=1.0, k_h=5e-4)
    ctrl = ai.AdaptiveInteractionController(
        reg,
        gains=gains,
        initial_parameters=truth * rng.uniform(0.7, 1.3, truth.size),
        initial_wrench=[1.0, 0, -0.5, 0, 0, 0],
        phase="free",
    )
    values, predicted = lyapunov_run(
        paper_robot,
        ctrl,
        ai.simulation.PinocchioPlant(paper_robot, None),
        truth,
        np.zeros(6),
        (1.0, 5e-4, 10.0),
    )
    steps = np.diff(values)
    assert np.all(steps <= 0.0), f"V increased by {steps.max():.3g}"
    mismatch = np.abs(steps - predicted[:-1]).max() / np.abs(predicted).max()
    assert mismatch < RELATIVE_TOLERANCE
    assert values[-1] < 0.96 * values[0]  # it really decreased (by 4.5 % here)


@pytest.mark.parametrize("name", ["paper_2dof", "ur5"])
def test_contact_law_15_decreases_v(robots, name):
    """Eq. (16): π̂ = π known, a constant wrench is estimated from ĥ = 0."""
    robot = robots[name]
    reg = ai.Regressor(robot)
    truth = reg.true_parameters()
    wrench = np.array([2.0, -1.0, 3.0, 0.0, 0.0, 0.0])
    gains = ai.Gains(k_d=10.0, lam=10.0, k_h=5e-4)
    ctrl = ai.AdaptiveInteractionController(reg, gains=gains, phase="contact")
    values, predicted = lyapunov_run(
        robot, ctrl, ConstantWrenchPlant(robot, wrench), truth, wrench, (1.0, 5e-4, 10.0)
    )
    steps = np.diff(values)
    assert np.all(steps <= 1e-12 * values[0]), f"V increased by {steps.max():.3g}"
    mismatch = np.abs(steps - predicted[:-1]).max() / np.abs(predicted).max()
    assert mismatch < RELATIVE_TOLERANCE
    assert values[-1] < 0.1 * values[0]
