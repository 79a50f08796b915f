"""Bumpless changes during a run: a phase switch, a blended gain change, a reset to the
initial gains."""

from __future__ import annotations

import numpy as np

import adaptive_interaction as ai

from .step_inputs import step_inputs

DT = 1e-3


def test_phase_switch_is_bumpless(paper_regressor: ai.Regressor) -> None:
    """The torque of (7) has the same form in every phase: at the same state, a ``contact``
    step right after ``free`` steps gives the same ``ĥ`` as a ``free`` step and a torque
    that differs exactly by ``Y Δπ̂``, the one increment of ``π̂`` the contact law skips."""
    a = ai.AdaptiveInteractionController(paper_regressor)
    b = ai.AdaptiveInteractionController(paper_regressor)
    for k in range(50):
        state = step_inputs(2, k)
        a.step(*state, DT)
        b.step(*state, DT)
    b.phase = "contact"
    q, dq, q_d, dq_d, ddq_d = step_inputs(2, 99)
    tau_free = a.step(q, dq, q_d, dq_d, ddq_d, DT).copy()
    tau_contact = b.step(q, dq, q_d, dq_d, ddq_d, DT).copy()
    lam = 10.0  # Gains() default Λ
    Y = paper_regressor(q, dq, dq_d + lam * (q_d - q), ddq_d + lam * (dq_d - dq))
    np.testing.assert_allclose(a.h_hat, b.h_hat, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(
        tau_free - tau_contact, Y @ (a.theta_hat - b.theta_hat), rtol=1e-9, atol=1e-10
    )


def test_gain_blending_removes_the_torque_step(paper_regressor: ai.Regressor) -> None:
    """A 4× change of ``K_D`` at a tracking error is a torque step of 3 K_D σ; blended over
    0.1 s the largest per-step change is about that step / 100 steps."""
    q = np.array([0.3, -1.2])
    state = (q, np.zeros(2), q + 0.01, np.zeros(2), np.zeros(2))

    def largest_jump(blend: float) -> float:
        ctrl = ai.AdaptiveInteractionController(paper_regressor, phase="fixed")
        previous = ctrl.step(*state, DT).copy()
        ctrl.set_gains(ai.Gains(k_d=40.0), blend_time=blend)
        jumps = []
        for _ in range(150):
            tau = ctrl.step(*state, DT).copy()
            jumps.append(float(np.max(np.abs(tau - previous))))
            previous = tau
        return max(jumps)

    sudden, blended = largest_jump(0.0), largest_jump(0.1)
    assert sudden > 0.5  # 30 N m s/rad × σ = 0.1 rad/s: 3 N m
    assert blended < 1.5 * sudden / 100


def test_reset_restores_the_initial_gains(paper_regressor: ai.Regressor) -> None:
    ctrl = ai.AdaptiveInteractionController(paper_regressor, gains=ai.Gains(k_d=10.0))
    ctrl.set_gains(ai.Gains(k_d=40.0))
    ctrl.reset()
    assert ctrl.gains.k_d == 10.0


def test_the_phases_use_the_gravity_the_regressor_was_made_with() -> None:
    """The regressor's polarised models copy the model's gravity when it is made; the RNEA
    path of the contact and fixed phases scales the same copy. So a gravity edited on the
    model afterwards changes neither, and "fixed" gives the "free" torque exactly at the
    same state and π̂ (with the model's live gravity, it gave 8.07 N m for 79.1)."""
    robot = ai.load_robot("paper_2dof")
    regressor = ai.Regressor(robot)
    free = ai.AdaptiveInteractionController(regressor, gains=ai.Gains.paper())
    fixed = ai.AdaptiveInteractionController(regressor, gains=ai.Gains.paper(), phase="fixed")
    gravity = robot.model.gravity
    gravity.linear = np.array([0.0, 0.0, -1.0])
    robot.model.gravity = gravity
    q, zero = np.array([0.3, 0.2]), np.zeros(2)
    np.testing.assert_allclose(
        fixed.step(q, zero, q, zero, zero, DT), free.step(q, zero, q, zero, zero, DT), rtol=1e-12
    )  # (the two paths are the same arithmetic in another order: rounding only)
    np.testing.assert_array_equal(regressor.gravity, [0.0, 0.0, -9.81])
    assert not regressor.gravity.flags.writeable
