"""Estimator safeguards in the step: projection, box, dead zone, leakage, torque saturation
(their settings and refusals: test_safeguard_settings.py; bumpless changes:
test_bumpless_changes.py)."""

from __future__ import annotations

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.control.safeguards import Safeguards

from .step_inputs import step_inputs

DT = 1e-3


def test_default_safeguards_change_nothing(paper_regressor: ai.Regressor) -> None:
    """``Safeguards()`` is inactive: the same torques and estimates, bit for bit."""
    plain = ai.AdaptiveInteractionController(paper_regressor)
    guarded = ai.AdaptiveInteractionController(paper_regressor, safeguards=Safeguards())
    assert not Safeguards().active
    for k in range(20):
        state = step_inputs(2, k)
        np.testing.assert_array_equal(plain.step(*state, DT), guarded.step(*state, DT))
    np.testing.assert_array_equal(plain.theta_hat, guarded.theta_hat)
    np.testing.assert_array_equal(plain.h_hat, guarded.h_hat)


@pytest.mark.parametrize("phase", ["free", "contact"])
def test_force_projection_bounds_the_estimate(paper_regressor: ai.Regressor, phase: str) -> None:
    """A persistent error drives ``ĥ`` far without projection; with it ``‖ĥ_f‖ ≤ max_force``."""
    bound = 2.0
    guard = Safeguards(max_force=bound)
    ctrl = ai.AdaptiveInteractionController(paper_regressor, safeguards=guard, phase=phase)
    free = ai.AdaptiveInteractionController(paper_regressor, phase=phase)
    q = np.array([0.3, -1.2])
    for _ in range(500):
        ctrl.step(q, np.zeros(2), q + 0.2, np.zeros(2), np.zeros(2), DT)
        free.step(q, np.zeros(2), q + 0.2, np.zeros(2), np.zeros(2), DT)
    assert np.linalg.norm(free.h_hat[:3]) > 10 * bound  # the bound is really reached
    assert np.linalg.norm(ctrl.h_hat[:3]) <= bound * (1 + 1e-12)


def test_parameter_box_holds_every_step(paper_regressor: ai.Regressor) -> None:
    """Law (8) with a fast gain leaves the URDF box within a few steps; projected, never."""
    guard = Safeguards.recommended(paper_regressor, factor=1.5, payload=0.0)
    gains = ai.Gains(k_pi=1e-3)
    ctrl = ai.AdaptiveInteractionController(paper_regressor, gains=gains, safeguards=guard)
    free = ai.AdaptiveInteractionController(paper_regressor, gains=gains)
    lower, upper = np.asarray(guard.parameter_lower), np.asarray(guard.parameter_upper)
    left = False
    for k in range(300):
        state = step_inputs(2, k)
        ctrl.step(*state, DT)
        free.step(*state, DT)
        theta = ctrl.theta_hat
        assert np.all(theta >= lower) and np.all(theta <= upper)
        left |= bool(np.any((free.theta_hat < lower) | (free.theta_hat > upper)))
    assert left


def test_dead_zone_stops_adaptation_below_threshold(paper_regressor: ai.Regressor) -> None:
    guard = Safeguards(dead_zone=0.01)
    ctrl = ai.AdaptiveInteractionController(paper_regressor, safeguards=guard)
    q = np.array([0.3, -1.2])
    before = ctrl.theta_hat
    ctrl.step(q, np.zeros(2), q + 1e-4, np.zeros(2), np.zeros(2), DT)  # ‖σ‖ ≈ 1.4e-3
    np.testing.assert_array_equal(ctrl.theta_hat, before)
    ctrl.step(q, np.zeros(2), q + 1e-2, np.zeros(2), np.zeros(2), DT)  # ‖σ‖ ≈ 0.14
    assert np.any(ctrl.theta_hat != before)


def test_leakage_decays_the_wrench_at_its_rate(paper_regressor: ai.Regressor) -> None:
    """With ``σ = 0`` exactly, law (15) with σ-modification is ``ĥ̇ = −ρ ĥ``: after ``k``
    steps ``ĥ = (1 − ρ dt)^k ĥ(0)`` (explicit Euler of the decay), to rounding."""
    rho = 2.0
    ctrl = ai.AdaptiveInteractionController(
        paper_regressor,
        safeguards=Safeguards(leakage=rho),
        phase="contact",
        initial_wrench=[0.0] * 6,
    )
    ctrl.h_hat = [1.0, 0, -3.0, 0, 0, 0]
    q = np.array([0.3, -1.2])
    for _ in range(100):
        ctrl.step(q, np.zeros(2), q, np.zeros(2), np.zeros(2), DT)
    expected = (1 - rho * DT) ** 100 * np.array([1.0, 0, -3.0])
    np.testing.assert_allclose(ctrl.h_hat[:3], expected, rtol=1e-12)


@pytest.mark.parametrize("phase", ["free", "contact"])
def test_saturation_clips_and_pauses_adaptation(paper_regressor: ai.Regressor, phase: str) -> None:
    limit = 1.0
    ctrl = ai.AdaptiveInteractionController(
        paper_regressor, safeguards=Safeguards(torque_limit=limit), phase=phase
    )
    q = np.array([0.3, -1.2])
    theta, h = ctrl.theta_hat, ctrl.h_hat
    tau = ctrl.step(q, np.zeros(2), q + 0.3, np.zeros(2), np.zeros(2), DT)
    assert ctrl.saturated
    assert np.all(np.abs(tau) <= limit)
    np.testing.assert_array_equal(ctrl.theta_hat, theta)  # paused: nothing adapted
    np.testing.assert_array_equal(ctrl.h_hat, h)
    # The same step unsaturated moves the estimates and returns the torque of (7).
    reference = ai.AdaptiveInteractionController(paper_regressor, phase=phase)
    unclipped = reference.step(q, np.zeros(2), q + 0.3, np.zeros(2), np.zeros(2), DT)
    assert np.max(np.abs(unclipped)) > limit


def test_ball_projection_keeps_the_direction_and_sets_the_norm() -> None:
    """Projection onto ``‖ĥ_f‖ ≤ F`` (and ``‖ĥ_m‖ ≤ M``) is radial: outside the ball the
    estimate is scaled to the sphere (same direction, norm exactly the bound); inside it is
    untouched; the box clips ``π̂`` per entry. Not zeroing, not clipping each component."""
    from adaptive_interaction.control.safeguards import limits_of

    settings = Safeguards(max_force=2.0, max_moment=0.5, parameter_lower=[-1.0, 0.0])
    wrench = ("fx", "fy", "fz", "mx", "my", "mz")
    limits = limits_of(settings, ("a", "b"), wrench, 2, np.zeros(8))
    estimate = np.array([-3.0, 0.5, 3.0, -4.0, 12.0, 0.3, -0.4, 0.0])
    limits.project_parameters(estimate[:2])
    limits.project_wrench(estimate[2:])
    np.testing.assert_array_equal(estimate[:2], [-1.0, 0.5])  # the box, per entry
    force = np.array([3.0, -4.0, 12.0])  # norm 13
    np.testing.assert_allclose(estimate[2:5], force * 2.0 / 13.0, rtol=1e-15)
    np.testing.assert_allclose(estimate[5:], [0.3, -0.4, 0.0])  # norm 0.5: on the sphere
    inside = np.array([0.0, 0.0, 1.0, -1.0, 1.0, 0.1, 0.1, 0.1])
    kept = inside.copy()
    limits.project_parameters(inside[:2])
    limits.project_wrench(inside[2:])
    np.testing.assert_array_equal(inside, kept)
    # Non-contiguous rows (fx, mz, fz).
    limits = limits_of(settings, ("a", "b"), ("fx", "mz", "fz"), 2, np.zeros(5))
    h = np.array([6.0, 1.0, -8.0])
    limits.project_wrench(h)
    np.testing.assert_allclose(h, [6.0 * 0.2, 0.5, -8.0 * 0.2], rtol=1e-15)


@pytest.mark.parametrize("phase", ["free", "contact"])
def test_projected_estimate_lies_on_the_sphere_along_the_free_direction(
    paper_regressor: ai.Regressor, phase: str
) -> None:
    """In the closed loop, the first step that leaves the ball ends on it, along the
    unprojected estimate of that same step (both start from the same ``ĥ``)."""
    bound = 2.0
    guard = Safeguards(max_force=bound)
    ctrl = ai.AdaptiveInteractionController(paper_regressor, safeguards=guard, phase=phase)
    q = np.array([0.3, -1.2])
    args = (q, np.zeros(2), q + 0.2, np.zeros(2), np.zeros(2), DT)
    for _ in range(500):
        before = ctrl.h_hat
        ctrl.step(*args)
        if np.linalg.norm(ctrl.h_hat[:3]) >= bound * (1 - 1e-12):
            break
    free = ai.AdaptiveInteractionController(paper_regressor, phase=phase)
    free.h_hat = before  # the increment K_h⁻¹ S J σ does not depend on π̂
    free.step(*args)
    unprojected = free.h_hat[:3]
    assert np.linalg.norm(unprojected) > bound  # the step really left the ball
    np.testing.assert_allclose(np.linalg.norm(ctrl.h_hat[:3]), bound, rtol=1e-12)
    direction = unprojected / np.linalg.norm(unprojected)
    np.testing.assert_allclose(ctrl.h_hat[:3], bound * direction, rtol=1e-9, atol=1e-12)


def test_leakage_decays_toward_the_initial_wrench_not_zero(
    paper_regressor: ai.Regressor,
) -> None:
    """σ-modification pulls ``ĥ`` back to ``ĥ(0)``: with ``σ = 0`` exactly,
    ``ĥ_k = ĥ(0) + (1 − ρ dt)^k (ĥ_0 − ĥ(0))``."""
    rho = 2.0
    initial = np.array([0.5, 0, -0.8, 0, 0, 0])
    ctrl = ai.AdaptiveInteractionController(
        paper_regressor, safeguards=Safeguards(leakage=rho), phase="contact", initial_wrench=initial
    )
    ctrl.h_hat = [1.0, 0, -3.0, 0, 0, 0]
    q = np.array([0.3, -1.2])
    for _ in range(100):
        ctrl.step(q, np.zeros(2), q, np.zeros(2), np.zeros(2), DT)
    expected = initial[:3] + (1 - rho * DT) ** 100 * (np.array([1.0, 0, -3.0]) - initial[:3])
    np.testing.assert_allclose(ctrl.h_hat[:3], expected, rtol=1e-12)


def test_parameter_leakage_decays_toward_the_initial_parameters(
    paper_regressor: ai.Regressor,
) -> None:
    """Law (8) with σ-modification and ``σ = 0``: ``π̂`` returns to ``π̂(0)`` (the URDF
    values) at the rate ρ, each entry by the same factor ``(1 − ρ dt)^k``."""
    rho = 3.0
    ctrl = ai.AdaptiveInteractionController(paper_regressor, safeguards=Safeguards(leakage=rho))
    initial = ctrl.theta_hat
    assert np.count_nonzero(initial) > 5  # a zero reference would not be distinguishable
    start = initial * 1.2 + 0.01
    ctrl.theta_hat = start
    q = np.array([0.3, -1.2])
    for _ in range(50):
        ctrl.step(q, np.zeros(2), q, np.zeros(2), np.zeros(2), DT)
    expected = initial + (1 - rho * DT) ** 50 * (start - initial)
    np.testing.assert_allclose(ctrl.theta_hat, expected, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("phase", ["free", "contact"])
def test_saturated_torque_is_the_held_estimates_torque_clipped(
    paper_regressor: ai.Regressor, phase: str
) -> None:
    """On a saturated step the torque is (7) with the estimates held, clipped to the limit
    per joint: a ``fixed``-phase controller gives the unclipped value."""
    limit = np.array([1.0, 50.0])  # joint 1 saturates, joint 2 does not
    ctrl = ai.AdaptiveInteractionController(
        paper_regressor, safeguards=Safeguards(torque_limit=limit), phase=phase
    )
    held = ai.AdaptiveInteractionController(paper_regressor, phase="fixed")
    q = np.array([0.3, -1.2])
    args = (q, np.zeros(2), q + 0.3, np.zeros(2), np.zeros(2), DT)
    tau = ctrl.step(*args).copy()
    unclipped = held.step(*args)
    assert ctrl.saturated and abs(unclipped[0]) > limit[0] and abs(unclipped[1]) < limit[1]
    np.testing.assert_allclose(tau, np.clip(unclipped, -limit, limit), rtol=1e-12, atol=1e-12)


def test_bounds_are_inclusive_and_each_side_works_alone(paper_regressor: ai.Regressor) -> None:
    """Initial parameters on a bound are inside; an upper bound alone projects; integer
    limits are read as floats and the stored arrays are read-only."""
    truth = paper_regressor.true_parameters()
    ai.AdaptiveInteractionController(paper_regressor, safeguards=Safeguards(parameter_upper=truth))
    ai.AdaptiveInteractionController(paper_regressor, safeguards=Safeguards(parameter_lower=truth))
    ctrl = ai.AdaptiveInteractionController(
        paper_regressor, safeguards=Safeguards(parameter_upper=truth), gains=ai.Gains(k_pi=1e-3)
    )
    for k in range(50):
        ctrl.step(*step_inputs(2, k), DT)
        assert np.all(ctrl.theta_hat <= truth)
    assert np.any(ctrl.theta_hat < truth)
    guard = Safeguards(torque_limit=[1, 2])
    assert guard.torque_limit.dtype == np.float64 and not guard.torque_limit.flags.writeable


def test_box_bounds_and_restrain_boundaries() -> None:
    """The box clips each entry to its own bounds; the dead zone is strict
    (``‖σ‖ = dead_zone`` adapts) and stops leakage inside it; leakage below 1/s leaks."""
    from adaptive_interaction.control.safeguards import limits_of

    settings = Safeguards(parameter_lower=[0.0, 1.0, 2.0], parameter_upper=[0.5, 1.5, 2.5])
    limits = limits_of(settings, ("a", "b", "c"), ("fz",), 1, np.array([0.1, 1.2, 2.2, 0.0]))
    parameters = np.array([0.2, -9.0, 9.0])
    limits.project_parameters(parameters)
    np.testing.assert_array_equal(parameters, [0.2, 1.0, 2.5])
    limits = limits_of(Safeguards(dead_zone=0.5), ("a",), ("fz",), 1, np.zeros(2))
    step = np.ones(2)
    limits.restrain(np.zeros(2), step, np.zeros(2), np.array([0.5, 0.0]), 1e-3)
    np.testing.assert_array_equal(step, 1.0)
    limits.restrain(np.zeros(2), step, np.zeros(2), np.array([0.4999, 0.0]), 1e-3)
    np.testing.assert_array_equal(step, 0.0)
    limits = limits_of(Safeguards(leakage=0.5), ("a",), ("fz",), 1, np.zeros(2))
    step = np.zeros(2)
    limits.restrain(np.array([2.0, -4.0]), step, np.zeros(2), np.zeros(1), 0.1)
    np.testing.assert_allclose(step, [-0.1, 0.2], rtol=1e-15)  # −ρ dt (current − reference)
    # Inside the dead zone nothing adapts, leakage included; outside, both act.
    both = limits_of(Safeguards(dead_zone=0.5, leakage=0.5), ("a",), ("fz",), 1, np.zeros(2))
    step = np.ones(2)
    both.restrain(np.array([2.0, -4.0]), step, np.zeros(2), np.array([0.1, 0.0]), 0.1)
    np.testing.assert_array_equal(step, 0.0)
    step = np.ones(2)
    both.restrain(np.array([2.0, -4.0]), step, np.zeros(2), np.array([1.0, 0.0]), 0.1)
    np.testing.assert_allclose(step, [0.9, 1.2], rtol=1e-15)


def test_saturation_state_and_negative_clipping(paper_regressor: ai.Regressor) -> None:
    """``saturated`` is False before any step and without a limit; a torque below
    ``−limit`` is clipped up to it."""
    plain = ai.AdaptiveInteractionController(paper_regressor, safeguards=Safeguards(dead_zone=1e-9))
    assert plain.saturated is False
    plain.step(*step_inputs(2), DT)
    assert plain.saturated is False
    limit = 1.0
    ctrl = ai.AdaptiveInteractionController(
        paper_regressor, safeguards=Safeguards(torque_limit=limit)
    )
    assert ctrl.saturated is False
    q = np.array([0.3, -1.2])
    held = ai.AdaptiveInteractionController(paper_regressor, phase="fixed")
    args = (q, np.zeros(2), q - 0.3, np.zeros(2), np.zeros(2), DT)
    unclipped = held.step(*args)
    tau = ctrl.step(*args)
    assert np.min(unclipped) < -limit
    np.testing.assert_allclose(tau, np.clip(unclipped, -limit, limit), rtol=1e-12, atol=1e-12)


def test_limit_bounds_are_read_only() -> None:
    """The torque limit is kept twice (an array for the clip, a float list for the fast
    test), so an edit in place would make the two disagree: the bounds refuse it."""
    from adaptive_interaction.control.limits import ParameterBox, TorqueLimit
    from adaptive_interaction.control.safeguards import limits_of

    settings = Safeguards(torque_limit=[1.0, 2.0], parameter_lower=0.0)
    limits = limits_of(settings, ("a", "b"), ("fz",), 2, np.zeros(3))
    box, torque = (
        next(x for x in limits.limits if isinstance(x, kind))
        for kind in (ParameterBox, TorqueLimit)
    )
    for bound in (torque.limit, box.lower, box.upper):
        with pytest.raises(ValueError, match="read-only"):
            bound[0] = 5.0
    assert limits.exceeds(np.array([1.5, 0.0])) is True  # the list matches the array
    assert limits.saturated is True
    assert limits.exceeds(np.array([0.5, -2.0])) is False  # |τ| = limit is within it


def test_what_the_controller_was_built_from_cannot_be_reassigned(
    paper_regressor: ai.Regressor,
) -> None:
    """The guard, the law and the wrench rows are made from ``safeguards``,
    ``parametrization`` and ``wrench`` in the constructor; reassigning one afterwards used
    to be accepted and ignored (a torque of 138 N m past a new 1 N m limit, "saturated"
    False). It is refused, and the controller keeps what it was built with."""
    ctrl = ai.AdaptiveInteractionController(paper_regressor)
    for name, value in (
        ("safeguards", Safeguards(torque_limit=1.0)),
        ("parametrization", "log-cholesky"),
        ("wrench", ("fz",)),
        ("regressor", ai.Regressor(ai.load_robot("paper_2dof"))),
        ("robot", ai.load_robot("paper_2dof")),
        ("nv", 3),
    ):
        with pytest.raises(AttributeError, match=f"AdaptiveInteractionController.{name} is fixed"):
            setattr(ctrl, name, value)
    assert ctrl.safeguards == Safeguards() and ctrl.parametrization == "euclidean"
    assert ctrl.wrench == ("fx", "fz")


def test_a_theta_hat_set_outside_the_box_is_refused(paper_regressor: ai.Regressor) -> None:
    """The constructor refuses a ``π̂(0)`` outside the box; the setter does too, naming the
    entries, and keeps ``π̂`` (accepted, ``link1.m = −5`` against a lower bound of 7.9 kg
    would stay for the whole run in the contact phase, which does not project)."""
    settings = Safeguards.recommended(paper_regressor)
    ctrl = ai.AdaptiveInteractionController(paper_regressor, safeguards=settings, phase="contact")
    before = ctrl.theta_hat
    bad = before.copy()
    bad[0] = -5.0
    with pytest.raises(ai.InvalidArgument, match=r"theta_hat.*\['link1.m'\] outside"):
        ctrl.theta_hat = bad
    np.testing.assert_array_equal(ctrl.theta_hat, before)
    inside = before * 1.1
    ctrl.theta_hat = inside
    np.testing.assert_array_equal(ctrl.theta_hat, inside)


def test_a_batch_fit_is_projected_onto_the_box(paper_regressor: ai.Regressor) -> None:
    """simulate's batch fit replaces ``π̂`` through the setter, so it is first projected onto
    the safeguards' box, as law (8) would project it at its next step: entries outside are
    clipped to the bound, the others kept."""
    lower, upper = np.zeros(paper_regressor.n_params), np.full(paper_regressor.n_params, 2.0)
    boxed = ai.AdaptiveInteractionController(
        paper_regressor, safeguards=Safeguards(parameter_lower=lower, parameter_upper=upper),
        initial_parameters=np.ones(paper_regressor.n_params),
    )  # fmt: skip
    fit = np.linspace(-1.0, 3.0, paper_regressor.n_params)
    np.testing.assert_array_equal(boxed.safeguards.in_box(fit), np.clip(fit, 0.0, 2.0))
    plain = ai.AdaptiveInteractionController(paper_regressor)
    np.testing.assert_array_equal(plain.safeguards.in_box(fit), fit)  # no box: unchanged


def test_an_estimate_set_in_components_not_estimated_is_refused(
    paper_regressor: ai.Regressor,
) -> None:
    """``ĥ`` is set as the full 6-vector; a value in a component the controller does not
    estimate is refused, not dropped silently ([1, 2, 3, 4, 5, 6] read as [1, 0, 3, 0, 0, 0])."""
    ctrl = ai.AdaptiveInteractionController(paper_regressor)  # estimates fx, fz
    with pytest.raises(ai.InvalidArgument, match=r"h_hat: expected zero in the components"):
        ctrl.h_hat = [1.0, 2.0, 3.0, 0.0, 0.0, 0.0]
    np.testing.assert_array_equal(ctrl.h_hat, 0.0)
    ctrl.h_hat = [1.0, 0.0, 3.0, 0.0, 0.0, 0.0]
    np.testing.assert_array_equal(ctrl.h_hat, [1.0, 0.0, 3.0, 0.0, 0.0, 0.0])


def test_a_wrench_set_outside_the_balls_is_refused(paper_regressor: ai.Regressor) -> None:
    """As ``theta_hat`` outside the box is: ``h_hat`` or ``initial_wrench`` beyond
    ``max_force`` would be projected onto the ball in one jump at the next contact step,
    so it is refused, naming the argument; inside the ball it is kept as given."""
    guard = Safeguards(max_force=1.0)
    ctrl = ai.AdaptiveInteractionController(paper_regressor, safeguards=guard)
    with pytest.raises(ai.InvalidArgument, match="^h_hat: expected a wrench within"):
        ctrl.h_hat = [10.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    ctrl.h_hat = [0.6, 0.0, -0.8, 0.0, 0.0, 0.0]  # on the sphere: inside
    np.testing.assert_array_equal(ctrl.h_hat[[0, 2]], [0.6, -0.8])
    with pytest.raises(ai.InvalidArgument, match="^initial_wrench: "):
        ai.AdaptiveInteractionController(
            paper_regressor, safeguards=guard, initial_wrench=[0.0, 0.0, 2.0, 0.0, 0.0, 0.0]
        )


def test_an_estimate_projected_onto_the_ball_can_be_set_back(paper_regressor: ai.Regressor) -> None:
    """The ball's scaling leaves the norm within a few ulps of the bound, above it as often
    as below: the check admits that, so ``ctrl.h_hat = ctrl.h_hat`` and a warm start from
    another controller's estimate work once adaptation has reached the sphere."""
    from adaptive_interaction.control.safeguards import limits_of

    limits = limits_of(
        Safeguards(max_force=2.5703184143482574), ("a",), ("fx", "fz"), 2, np.zeros(3)
    )
    rng = np.random.default_rng(7)
    for _ in range(200):
        wrench = rng.normal(size=2) * 10.0
        limits.project_wrench(wrench)
        limits.check_wrench_inside("h_hat", wrench)  # on the sphere: accepted
    with pytest.raises(ai.InvalidArgument, match="^h_hat: "):
        limits.check_wrench_inside("h_hat", np.array([2.5703184143482574 * (1 + 1e-9), 0.0]))


def test_box_bounds_may_mix_a_scalar_and_an_array_and_name_crossed_entries() -> None:
    """A scalar lower bound with per-entry upper bounds is a box (broadcast, as the
    controller reads it); bounds of two lengths are refused by shape, and an upper bound
    below its lower bound by entry."""
    box = Safeguards(parameter_lower=0.0, parameter_upper=[1.0, 2.0])
    np.testing.assert_array_equal(box.in_box([-1.0, 3.0]), [0.0, 2.0])
    with pytest.raises(ai.InvalidArgument, match=r"lower bounds' shape \(3,\), got shape \(2,\)"):
        Safeguards(parameter_lower=[0.0, 3.0, 1.0], parameter_upper=[1.0, 2.0])
    with pytest.raises(ai.InvalidArgument, match=r"upper < lower at entries \[1\]"):
        Safeguards(parameter_lower=[0.0, 3.0], parameter_upper=[1.0, 2.0])
    with pytest.raises(ai.InvalidArgument, match=r"upper < lower at entries \[0\]"):
        Safeguards(parameter_lower=5.0, parameter_upper=[1.0, 7.0])
