"""Gains changed during a run (``set_gains``): the period check and a refused step."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import adaptive_interaction as ai


def _controller(paper_robot: ai.Robot) -> ai.AdaptiveInteractionController:
    return ai.AdaptiveInteractionController(ai.Regressor(paper_robot), gains=ai.Gains.paper())


def test_a_new_slope_is_checked_against_the_period(paper_robot):
    """``Λ dt ≤ 0.5`` holds for gains set during a run as for the initial ones: Λ = 2000 at
    1 kHz (Λ dt = 2) is refused on the next step, as a new controller refuses it."""
    ctrl, zero = _controller(paper_robot), np.zeros(2)
    ctrl.step(zero, zero, zero, zero, zero, 1e-3)
    ctrl.set_gains(ai.Gains(lam=2000.0))
    with pytest.raises(ai.InvalidArgument, match="dt"):
        ctrl.step(zero, zero, zero, zero, zero, 1e-3)


def test_the_first_period_is_checked_whatever_its_value(paper_robot):
    """A new controller checks its first step's period like any later one: dt = 1 s at the
    paper's Λ = 10 /s (Λ dt = 10 > 0.5) is refused, and refused again on the next try."""
    ctrl, zero = _controller(paper_robot), np.zeros(2)
    for _ in range(2):
        with pytest.raises(ai.InvalidArgument, match="^dt: .*Λ = 10 /s"):
            ctrl.step(zero, zero, zero, zero, zero, 1.0)


@pytest.mark.parametrize("blend_time", [0.1, 1.0])
def test_a_blend_toward_a_too_steep_slope_is_refused_at_once(paper_robot, blend_time):
    """A blend reaches its end's Λ, so ``Λ dt ≤ 0.5`` is checked against the end from the
    first step (at 100 Hz, Λ = 200 /s gives Λ dt = 2): a blended change is refused as the
    direct one is, and the refused steps leave the blend at its start. (Checking only
    the first step's Λ, 2 % of the way, would let it run at Λ dt = 2.)"""
    ctrl, zero, dt = _controller(paper_robot), np.zeros(2), 0.01
    ctrl.step(zero, zero, zero, zero, zero, dt)
    ctrl.set_gains(ai.Gains(lam=200.0), blend_time=blend_time)
    for _ in range(3):
        with pytest.raises(ai.InvalidArgument, match="Λ = 200"):
            ctrl.step(zero, zero, zero, zero, zero, dt)
    np.testing.assert_array_equal(ctrl._period.schedule.lam, ai.Gains.paper().lam)
    ctrl.set_gains(ai.Gains.paper(), blend_time=blend_time)  # back down: accepted
    ctrl.step(zero, zero, zero, zero, zero, dt)


def test_the_period_check_follows_a_blend_down(paper_robot):
    """Blending Λ down from 100 to 10 /s over 0.1 s, a step of 6 ms is checked at the Λ it
    would run with: refused at the start (Λ = 94.6 after it, Λ dt = 0.57), accepted
    halfway (Λ = 49.6, Λ dt = 0.30)."""
    ctrl, zero = _controller(paper_robot), np.zeros(2)
    ctrl.set_gains(ai.Gains(lam=100.0))
    ctrl.step(zero, zero, zero, zero, zero, 1e-3)
    ctrl.set_gains(ai.Gains(lam=10.0), blend_time=0.1)
    with pytest.raises(ai.InvalidArgument, match="dt"):
        ctrl.step(zero, zero, zero, zero, zero, 0.006)
    for _ in range(50):
        ctrl.step(zero, zero, zero, zero, zero, 1e-3)
    ctrl.step(zero, zero, zero, zero, zero, 0.006)
    np.testing.assert_allclose(ctrl._period.schedule.lam, 49.6, rtol=1e-12)


def test_a_refused_step_does_not_advance_a_blend(paper_robot):
    """20 steps refused for a NaN velocity leave a 10 ms blend of K_D (10 → 40) at its start:
    the first accepted step then moves K_D by one period's share, 3 N m s/rad, not 30."""
    ctrl, zero = _controller(paper_robot), np.zeros(2)
    ctrl.set_gains(ai.Gains(k_d=40.0), blend_time=0.01)
    for _ in range(20):
        with pytest.raises(ai.NonFiniteValue, match="dq"):
            ctrl.step(zero, np.array([np.nan, 0.0]), zero, zero, zero, 1e-3)
    ctrl.step(zero, zero, zero, zero, zero, 1e-3)
    np.testing.assert_allclose(
        ctrl._period.schedule.k_d, 13.0, rtol=1e-12
    )  # 10 + 30 · (1 ms / 10 ms)


def test_an_overflowing_torque_is_named_so(paper_robot):
    """A finite torque whose sum of squares overflows is refused as overflowing, not called
    non-finite (contact phase: no adaptation, the torque is Y π̂ + Jᵀ ĥ + ...). The inputs
    are ordinary; the estimate ĥ = 1e200 N is what overflows (an input of that size is
    refused by name earlier, in the input checks)."""
    ctrl, zero = _controller(paper_robot), np.zeros(2)
    ctrl.phase = "contact"
    ctrl.h_hat = np.array([1e200, 0.0, 1e200, 0.0, 0.0, 0.0])
    q = np.array([0.3, -1.2])
    with pytest.warns(RuntimeWarning), pytest.raises(ai.NonFiniteTorque, match="an overflowing"):
        ctrl.step(q, zero, q, zero, zero, 1e-3)


def _light_arm(tmp_path) -> ai.Robot:
    from .small_arms import LIGHT_3R

    urdf = tmp_path / "light3.urdf"
    urdf.write_text(LIGHT_3R)
    return ai.load_robot(str(urdf))


def test_a_damping_too_heavy_for_the_arm_is_named_at_its_first_step(tmp_path):
    """Table 3's K_D = 10 N m s/rad on a 0.6 kg 3R arm: λ_max(B⁻¹ K_D) is thousands per
    second, so at 1 kHz ``σ`` is multiplied by about 1 − λ dt each period and the torque
    grows 1, 19, 6e3, 4e9 N m (on a lighter 2R). The first step
    warns (DivergingDamping, once), naming the gain, the rate and the period it needs;
    the same K_D at that period, and the arm's own gains (Gains.for_robot), do not warn.
    A warning, not an error: one step off the loop is still a valid evaluation of (7)."""
    robot = _light_arm(tmp_path)
    regressor = ai.Regressor(robot)
    q, zero = np.array([0.2, 0.6, -0.9]), np.zeros(3)
    heavy = ai.AdaptiveInteractionController(regressor, gains=ai.Gains.paper())
    with pytest.warns(ai.errors.DivergingDamping, match=r"gains.k_d = \[10. 10. 10.\] N m s/rad"):
        heavy.step(q, zero, q + 0.01, zero, zero, 1e-3)
    from adaptive_interaction.control.gains import DIVERGING_DAMPING_STEP, damping_rate

    rate = damping_rate(robot, q, np.full(3, 10.0))
    assert rate * 1e-3 > DIVERGING_DAMPING_STEP
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        heavy.step(q, zero, q + 0.01, zero, zero, 1e-3)  # once only
        fine = ai.AdaptiveInteractionController(regressor, gains=ai.Gains.paper())
        fine.step(q, zero, q + 0.01, zero, zero, 0.9 * DIVERGING_DAMPING_STEP / rate)
        default = ai.AdaptiveInteractionController(regressor)  # Gains.for_robot
        default.step(q, zero, q + 0.01, zero, zero, 1e-3)


def test_the_damping_check_follows_new_gains_and_skips_a_bad_first_q(tmp_path):
    """``set_gains`` checks its K_D again at the next step (here up to a blend's end); a
    non-finite first ``q`` is named as such, not used for the inertia."""
    robot = _light_arm(tmp_path)
    q, zero = np.array([0.2, 0.6, -0.9]), np.zeros(3)
    heavy = ai.AdaptiveInteractionController(ai.Regressor(robot), gains=ai.Gains.paper())
    with pytest.raises(ai.NonFiniteValue, match="q"):
        heavy.step(np.array([np.nan, 0.6, -0.9]), zero, q, zero, zero, 1e-3)
    with pytest.warns(
        ai.errors.DivergingDamping
    ):  # (a rate taken at the NaN q would be NaN: silent)
        heavy.step(q, zero, q, zero, zero, 1e-3)
    ctrl = ai.AdaptiveInteractionController(ai.Regressor(robot))
    ctrl.step(q, zero, q, zero, zero, 1e-3)
    ctrl.set_gains(ai.Gains.paper(), blend_time=0.5)
    with pytest.warns(ai.errors.DivergingDamping):
        ctrl.step(q, zero, q, zero, zero, 1e-3)


@pytest.mark.parametrize("name", ai.scenarios.names())
def test_no_registered_scenario_has_a_diverging_damping(name):
    """The library's own gains are sized to their arms: the first step of every registered
    scenario, at its start configuration, does not warn (Table 3's K_D = 10 would on the
    xArm7 and the Kinova: λ dt = 73 and 13 at their tasks' start)."""
    from adaptive_interaction.simulation.build import (
        build_controller,
        build_tracker,
        task_start_configuration,
    )

    scenario = ai.scenarios.get(name)
    controller = build_controller(scenario)
    q = task_start_configuration(scenario, build_tracker(scenario))
    zero = np.zeros(scenario.robot.nv)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ai.errors.DivergingDamping)
        controller.step(q, zero, q, zero, zero, scenario.dt)


def test_gains_for_a_contact_the_rate_cannot_resolve_warn(tmp_path):
    """``Gains.for_robot(..., contact_stiffness=k)`` on a light arm, in a user's own loop:
    at 1e7 N/m the tip's contact rings far faster than a 1 kHz loop samples (ω_c dt > 1),
    and the torques grow to 3e51 N m before the plant fails (1e6 on a lighter
    2R). The gains warn, naming the rate needed; a surface the loop
    resolves does not warn, and ``arm_task``, which checks along its own normal, does not."""
    robot = _light_arm(tmp_path)
    q = np.array([0.2, 0.6, -0.9])
    with pytest.warns(
        ai.errors.UnresolvedContact, match=r"1e\+07 N/m is too stiff for light3 at 1000 Hz"
    ):
        ai.Gains.for_robot(robot, q, contact_stiffness=1e7)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ai.errors.UnresolvedContact)
        ai.Gains.for_robot(robot, q, contact_stiffness=1e3)
        ai.Gains.for_robot(robot, q, contact_stiffness=1e7, control_rate=2e5)


def test_the_damping_bound_counts_the_slope_and_skips_a_massless_joint(tmp_path):
    """The boundary is ``(λ + Λ) dt = 2``: K_D giving λ dt = 1.7 warns with
    Λ dt = 0.4 and not with Λ dt = 0.1. A joint moving no mass (a singular B) has no rate
    to check: the step runs, as before the check (it raised ModelError for a while)."""
    from adaptive_interaction.control.gains import damping_rate

    robot = _light_arm(tmp_path)
    q, zero, dt = np.array([0.2, 0.6, -0.9]), np.zeros(3), 1e-3
    k_d = 1.7 / dt / damping_rate(robot, q, np.ones(3))  # λ ∝ K_D: λ dt = 1.7
    for lam, warns in ((400.0, True), (100.0, False)):
        ctrl = ai.AdaptiveInteractionController(
            ai.Regressor(robot), gains=ai.Gains(k_d=k_d, lam=lam, k_pi=1.0, k_h=1e-3)
        )
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            ctrl.step(q, zero, q, zero, zero, dt)
        assert any(w.category is ai.errors.DivergingDamping for w in caught) == warns, lam
    urdf = tmp_path / "massless.urdf"
    text = ai.load_robot("paper_2dof").urdf_path.read_text()
    start = text.index("<inertial>", text.index('<link name="link2"'))
    urdf.write_text(text[:start] + text[text.index("</inertial>", start) + 11 :])
    massless = ai.load_robot(str(urdf))
    ctrl = ai.AdaptiveInteractionController(ai.Regressor(massless), gains=ai.Gains.paper())
    assert np.all(
        np.isfinite(
            ctrl.step(
                np.array([0.3, 0.2]),
                np.zeros(2),
                np.array([0.3, 0.2]),
                np.zeros(2),
                np.zeros(2),
                dt,
            )
        )
    )
