"""Control law (7) and estimation laws (8), (15) of AdaptiveInteractionController."""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

import adaptive_interaction as ai
from adaptive_interaction.dynamics.information import information_matrix
from adaptive_interaction.dynamics.wrench import wrench_indices

from .conftest import random_state, traced_allocation

#: Single steps with gains chosen for the equations, not for the arm's inertia (the
#: warning is for closed loops: tests/test_gain_changes.py).
pytestmark = pytest.mark.filterwarnings("ignore::adaptive_interaction.errors.DivergingDamping")

DT = 1e-3


def reference_step(ctrl, q, dq, q_d, dq_d, ddq_d, dt, adapt_parameters, adapt_wrench):
    """Eqs. (7), (8), (15) written out densely, with the semi-implicit ordering."""
    robot, reg = ctrl.robot, ctrl.regressor
    gains = ctrl.gains
    lam = np.broadcast_to(gains.lam, (robot.nv,))
    e = pin.difference(robot.model, q, q_d)
    de = dq_d - dq
    sigma = de + lam * e
    dq_r, ddq_r = dq_d + lam * e, ddq_d + lam * de
    Y = reg(q, dq, dq_r, ddq_r)
    J = pin.computeFrameJacobian(
        robot.model, robot.model.createData(), q, robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED
    )
    rows = list(wrench_indices(ctrl.wrench))
    JS = J[rows]
    theta, h = ctrl.theta_hat, ctrl.h_hat[rows]
    if adapt_parameters:
        theta = theta + dt * (Y.T @ sigma) / np.broadcast_to(gains.k_pi, theta.shape)
    if adapt_wrench:
        h = h + dt * (JS @ sigma) / np.broadcast_to(gains.k_h, h.shape)
    tau = Y @ theta + JS.T @ h + np.broadcast_to(gains.k_d, (robot.nv,)) * sigma
    return tau, theta, h


@pytest.mark.parametrize("name", ["paper_2dof", "panda", "kinova", "xarm7"])
@pytest.mark.parametrize(
    ("phase", "adapt_parameters", "adapt_wrench"),
    [
        ("free", True, True),
        ("contact", False, True),
        ("fixed", False, False),
        ("identify", True, False),
    ],
)
def test_step_matches_the_equations(robots, name, phase, adapt_parameters, adapt_wrench):
    robot = robots[name]
    rng = np.random.default_rng(1)
    reg = ai.Regressor(robot)
    theta0 = reg.true_parameters() * rng.uniform(0.8, 1.2, reg.n_params)
    gains = ai.Gains(k_d=rng.uniform(5, 15, robot.nv), lam=7.0, k_pi=0.3, k_h=1e-3)
    ctrl = ai.AdaptiveInteractionController(
        reg,
        gains=gains,
        initial_parameters=theta0,
        initial_wrench=rng.normal(size=6),
        phase=phase,
    )
    for _ in range(3):
        q, dq, _, _ = random_state(robot, rng)
        q_d, dq_d, ddq_d = random_state(robot, rng)[:3]
        dq_d, ddq_d = rng.normal(size=(2, robot.nv))
        expected, theta, h = reference_step(
            ctrl, q, dq, q_d, dq_d, ddq_d, DT, adapt_parameters, adapt_wrench
        )
        tau = ctrl.step(q, dq, q_d, dq_d, ddq_d, DT)
        # contact/fixed evaluate Y π̂ by two RNEA passes instead of the regressor: equal up
        # to rounding (relative 1e-10 of the torque scale).
        scale = max(1.0, float(np.max(np.abs(expected))))
        np.testing.assert_allclose(tau, expected, atol=1e-10 * scale)
        np.testing.assert_allclose(ctrl.theta_hat, theta, atol=1e-12)
        np.testing.assert_allclose(ctrl.h_hat[list(wrench_indices(ctrl.wrench))], h, atol=1e-12)


def test_h_hat_is_zero_where_not_estimated(paper_robot):
    ctrl = ai.AdaptiveInteractionController(ai.Regressor(paper_robot), phase="contact")
    assert ctrl.wrench == ("fx", "fz")
    q = np.array([0.3, -1.2])
    for _ in range(5):
        ctrl.step(q, np.zeros(2), q + 0.01, np.ones(2), np.zeros(2), DT)
    h = ctrl.h_hat
    assert h.shape == (6,)
    assert h[0] != 0 and h[2] != 0
    np.testing.assert_array_equal(h[[1, 3, 4, 5]], 0.0)


def test_reset_restores_estimates_and_phase(paper_robot):
    ctrl = ai.AdaptiveInteractionController(ai.Regressor(paper_robot), phase="free")
    theta0 = ctrl.theta_hat
    q = np.array([0.3, -1.2])
    ctrl.step(q, np.zeros(2), q + 0.05, np.ones(2), np.ones(2), DT)
    ctrl.phase = "fixed"
    assert not np.allclose(ctrl.theta_hat, theta0)
    assert ctrl.last_regressor_transposed is not None and np.any(ctrl.sigma != 0.0)
    ctrl.reset()
    np.testing.assert_array_equal(ctrl.theta_hat, theta0)
    np.testing.assert_array_equal(ctrl.h_hat, 0.0)
    assert ctrl.phase == ai.Phase.FREE == "free"
    # No step since: nothing of the last run's step is left to read.
    assert ctrl.last_regressor_transposed is None
    np.testing.assert_array_equal(ctrl.sigma, 0.0)


def test_step_returns_its_own_buffers_and_allocates_only_in_pinocchio(robots):
    """The torque comes in one of two buffers of the controller's own, in turn. The
    library's own code allocates nothing per step; the only per-step allocations are the
    arrays Pinocchio's Python bindings return (two regressor matrices, one Jacobian)."""
    robot = robots["panda"]
    reg = ai.Regressor(robot)
    ctrl = ai.AdaptiveInteractionController(reg, phase="free")
    rng = np.random.default_rng(0)
    q, dq, _, _ = random_state(robot, rng)
    q_d, dq_d, ddq_d = q + 0.01, rng.normal(size=7), rng.normal(size=7)
    first = ctrl.step(q, dq, q_d, dq_d, ddq_d, DT)
    second = ctrl.step(q, dq, q_d, dq_d, ddq_d, DT)
    assert second is not first and ctrl.step(q, dq, q_d, dq_d, ddq_d, DT) is first
    binding_bytes = 8 * (2 * robot.nv * reg.n_inertial + 6 * robot.nv)

    def step(_: int) -> None:
        tau = ctrl.step(q, dq, q_d, dq_d, ddq_d, DT)
        assert tau is first or tau is second

    current, peak = traced_allocation(step)  # after ALLOCATION_WARM_UP untraced steps
    # Nothing is kept from step to step, and at no time more than the binding's arrays
    # (plus 2 KiB of interpreter bookkeeping) is alive.
    assert current < 2048
    assert peak < binding_bytes + 2048


class TestBadInput:
    @pytest.fixture()
    def ctrl(self, paper_robot):
        return ai.AdaptiveInteractionController(ai.Regressor(paper_robot))

    @pytest.fixture()
    def args(self):
        q = np.array([0.3, -1.2])
        return [q, np.zeros(2), q.copy(), np.zeros(2), np.zeros(2), DT]

    @pytest.mark.parametrize(
        ("index", "name"), [(0, "q"), (1, "dq"), (2, "q_d"), (3, "dq_d"), (4, "ddq_d")]
    )
    def test_wrong_shape_names_the_argument(self, ctrl, args, index, name):
        args[index] = np.zeros(3)
        with pytest.raises(
            ai.InvalidArgument, match=rf"^{name}: expected a vector of shape \(2,\)"
        ):
            ctrl.step(*args)

    @pytest.mark.parametrize(("index", "name"), [(0, "q"), (1, "dq"), (4, "ddq_d")])
    @pytest.mark.parametrize("bad", [np.nan, np.inf])
    def test_non_finite_input_raises_and_keeps_estimates(self, ctrl, args, index, name, bad):
        theta, h = ctrl.theta_hat, ctrl.h_hat
        args[index] = args[index].copy()
        args[index][1] = bad
        with pytest.raises(ai.NonFiniteValue, match=rf"^{name}: expected finite values"):
            ctrl.step(*args)
        np.testing.assert_array_equal(ctrl.theta_hat, theta)
        np.testing.assert_array_equal(ctrl.h_hat, h)

    @pytest.mark.parametrize("phase", ["free", "contact"])
    @pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
    def test_non_finite_input_is_named_before_any_numpy_warning(
        self, paper_robot, args, phase, bad
    ):
        """The input is checked before any product, so no NumPy RuntimeWarning comes
        first: under ``python -W error`` (or pytest's ``filterwarnings = error``) one of
        them would be what the user gets instead of ``NonFiniteValue``."""
        ctrl = ai.AdaptiveInteractionController(ai.Regressor(paper_robot), phase=phase)
        args[1] = np.array([bad, 0.0])
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # any warning would be raised here
            with pytest.raises(ai.NonFiniteValue, match=r"^dq: expected finite values"):
                ctrl.step(*args)

    @pytest.mark.parametrize("phase", ["free", "contact"])
    @pytest.mark.parametrize("guarded", [False, True])
    @pytest.mark.parametrize("filter_", ["default", "error"])
    def test_a_huge_input_is_the_same_typed_error_under_any_warnings_filter(
        self, paper_robot, args, phase, guarded, filter_
    ):
        """An input whose square overflows (|x| >= 1e154) is refused by name, the same
        way whatever the filter and the safeguards, estimates kept (unchecked, 1e300 rad/s²
        gives NonFiniteTorque under ``-W error`` but, with the recommended safeguards, a
        clipped torque [200, 200] and a NumPy warning otherwise)."""
        regressor = ai.Regressor(paper_robot)
        safeguards = ai.Safeguards.recommended(regressor) if guarded else None
        ctrl = ai.AdaptiveInteractionController(regressor, phase=phase, safeguards=safeguards)
        theta, h = ctrl.theta_hat, ctrl.h_hat
        args[4] = np.array([1e300, 0.0])
        with warnings.catch_warnings():
            warnings.simplefilter(filter_)
            with pytest.raises(ai.NonFiniteValue, match=r"^ddq_d: expected magnitudes below"):
                ctrl.step(*args)
        np.testing.assert_array_equal(ctrl.theta_hat, theta)
        np.testing.assert_array_equal(ctrl.h_hat, h)

    def test_lists_are_accepted(self, ctrl, args):
        tau = ctrl.step(*[list(a) for a in args[:5]], DT)
        assert np.all(np.isfinite(tau))

    @pytest.mark.parametrize("dt", [0.0, -1e-3, np.nan, np.inf, "0.001"])
    def test_bad_dt(self, ctrl, args, dt):
        args[5] = dt
        with pytest.raises(ai.InvalidArgument, match="^dt: "):
            ctrl.step(*args)

    @pytest.mark.parametrize("field", ["k_d", "lam", "k_pi", "k_h"])
    @pytest.mark.parametrize("value", [0.0, -1.0, np.nan, [1.0, -2.0]])
    def test_non_positive_gains(self, field, value):
        with pytest.raises(ai.InvalidArgument, match=rf"^gains.{field}: "):
            ai.Gains(**{field: value})

    def test_gain_of_wrong_length(self, paper_robot):
        with pytest.raises(ai.InvalidArgument, match=r"^gains.k_d: .*shape \(2,\)"):
            ai.AdaptiveInteractionController(
                ai.Regressor(paper_robot), gains=ai.Gains(k_d=[1, 2, 3])
            )

    @pytest.mark.parametrize("wrench", [("fx", "fq"), ("fx", "fx"), (), "fx"])
    def test_bad_wrench_components(self, paper_robot, wrench):
        with pytest.raises(ai.InvalidArgument, match="^wrench: "):
            ai.AdaptiveInteractionController(ai.Regressor(paper_robot), wrench=wrench)

    def test_unknown_phase(self, ctrl):
        with pytest.raises(ai.InvalidArgument, match=r"^phase: expected one of \['free'"):
            ctrl.phase = "pressing"

    def test_initial_parameters_shape(self, paper_robot):
        with pytest.raises(ai.InvalidArgument, match="^initial_parameters: "):
            ai.AdaptiveInteractionController(ai.Regressor(paper_robot), initial_parameters=[1.0])

    def test_non_finite_torque_from_finite_inputs(self, ctrl, args):
        ctrl.theta_hat = np.full(ctrl.n_params, 1e300)
        with pytest.raises(ai.NonFiniteTorque, match="^tau: "):
            ctrl.step(*args)

    @pytest.mark.parametrize("phase", ["free", "identify", "contact", "fixed"])
    def test_a_failed_step_leaves_the_torque_and_the_rate_it_returned(self, paper_robot, phase):
        """A loop that sends the last torque again when a step fails sends a finite one: a
        failed step writes into the other buffer, and ``h_hat_rate`` stays that of the last
        step that succeeded (its increment over its own period, not the failed step's)."""
        ctrl = ai.AdaptiveInteractionController(ai.Regressor(paper_robot), phase=phase)
        q, dq = np.array([0.3, -1.2]), np.array([0.2, -0.1])
        tau = ctrl.step(q, dq, q + 0.01, np.zeros(2), np.zeros(2), DT)
        held, rate = tau.copy(), ctrl.h_hat_rate
        with pytest.raises(ai.NonFiniteValue):
            ctrl.step(q, np.array([np.nan, 0.0]), q + 0.01, np.zeros(2), np.zeros(2), 2 * DT)
        ctrl.theta_hat = np.full(ctrl.n_params, 1e300)
        with pytest.raises(ai.NonFiniteTorque):
            ctrl.step(q, dq, q + 0.01, np.zeros(2), np.zeros(2), 2 * DT)
        np.testing.assert_array_equal(tau, held)
        assert np.all(np.isfinite(tau))
        np.testing.assert_array_equal(ctrl.h_hat_rate, rate)

    def test_errors_are_value_errors(self):
        assert issubclass(ai.InvalidArgument, ValueError)
        assert issubclass(ai.RobotNotFound, LookupError)
        assert issubclass(ai.FrameNotFound, LookupError)
        assert issubclass(ai.ScenarioNotFound, LookupError)
        for error in (ai.InvalidArgument, ai.RobotNotFound, ai.NonFiniteTorque):
            assert issubclass(error, ai.AdaptiveInteractionError)


def test_adaptation_gain_makes_excited_directions_isotropic(paper_robot):
    reg = ai.Regressor(paper_robot)
    trajectory = ai.reference.ExcitingTrajectory.random(np.array([0.7, -1.6]), 20.0, seed=1)
    M = information_matrix(reg, [trajectory.sample(t) for t in np.linspace(0, 20, 400)])
    K = ai.control.adaptation_gain(M, rate=15.0, regularization=1e-6)
    np.linalg.cholesky(K)  # symmetric positive definite: the Lyapunov argument holds
    rates = np.sort(np.linalg.eigvals(np.linalg.solve(K, M)).real)
    excited = rates[rates > 1.0]
    # 9 identifiable combinations on the planar arm (20 body parameters, 2 friction and
    # 2 armature columns, minus unexcited and collinear ones); each adapts at `rate`
    # λ/(λ + ε λ_max) of it, with ε = 1e-6: a 1 % deficit only for λ < 1e-4 λ_max.
    assert excited.size == 9
    assert np.all(excited <= 15.0 * (1 + 1e-9))
    assert np.all(excited > 15.0 * (1 - 1e-2))
    ctrl = ai.AdaptiveInteractionController(reg, gains=ai.Gains(k_pi=K), phase="identify")
    assert np.all(np.isfinite(ctrl.step(*[np.full(2, 0.1)] * 5, DT)))


def test_matrix_gain_must_be_positive_definite():
    with pytest.raises(ai.InvalidArgument, match="^gains.k_pi: expected a positive definite"):
        ai.Gains(k_pi=-np.eye(3))
    with pytest.raises(ai.InvalidArgument, match="^gains.k_pi: expected a symmetric"):
        ai.Gains(k_pi=np.arange(9.0).reshape(3, 3) + 10 * np.eye(3))


def test_observability_of_the_wrench_components(paper_robot):
    """Condition (18): the planar arm cannot feel fy (its S J row is zero)."""
    q = np.array([0.3, -1.2])
    planar = ai.AdaptiveInteractionController(ai.Regressor(paper_robot))
    assert planar.observability(q) > 0.1
    planar.check_observability(q)
    sideways = ai.AdaptiveInteractionController(ai.Regressor(paper_robot), wrench=("fx", "fy"))
    assert sideways.observability(q) < 1e-12
    with pytest.raises(ai.errors.NotObservable, match=r"^wrench: the components \['fx', 'fy'\]"):
        sideways.check_observability(q)
    # Stretched out, the arm cannot push along its own axis either (a singularity).
    assert planar.observability(np.array([0.0, 0.0])) < 1e-12


def test_matrix_and_per_component_gains_switching_phases_and_jittery_dt(robots):
    """The dense equations hold for a full K_π matrix, a per-component K_h, a dt that changes
    every step and phases that switch mid-run."""
    robot = robots["panda"]
    reg = ai.Regressor(robot)
    rng = np.random.default_rng(4)
    A = rng.normal(size=(reg.n_params, reg.n_params))
    k_pi = A @ A.T / reg.n_params + np.eye(reg.n_params)
    gains = ai.Gains(k_d=rng.uniform(5, 15, 7), lam=8.0, k_pi=k_pi, k_h=[1e-3, 2e-3, 5e-4])
    ctrl = ai.AdaptiveInteractionController(reg, gains=gains, phase="free")
    laws = {
        "free": (True, True),
        "contact": (False, True),
        "identify": (True, False),
        "fixed": (False, False),
    }
    inverse = np.linalg.inv(k_pi)
    for phase in ["free", "contact", "free", "identify", "fixed", "contact"]:
        ctrl.phase = phase
        dt = float(rng.uniform(0.8e-3, 1.2e-3))
        q, dq, _, _ = random_state(robot, rng)
        q_d, dq_d, ddq_d = q + 0.01, rng.normal(size=7), rng.normal(size=7)
        adapt_parameters, adapt_wrench = laws[phase]
        # reference_step with the matrix gain: replace the diagonal division.
        Y = reg(q, dq, dq_d + 8.0 * (q_d - q), ddq_d + 8.0 * (dq_d - dq))
        sigma = (dq_d - dq) + 8.0 * (q_d - q)
        J = pin.computeFrameJacobian(
            robot.model, robot.model.createData(), q, robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED
        )[:3]
        theta, h = ctrl.theta_hat, ctrl.h_hat[:3]
        if adapt_parameters:
            theta = theta + dt * inverse @ (Y.T @ sigma)
        if adapt_wrench:
            h = h + dt * (J @ sigma) / np.array([1e-3, 2e-3, 5e-4])
        expected = Y @ theta + J.T @ h + gains.k_d * sigma
        tau = ctrl.step(q, dq, q_d, dq_d, ddq_d, dt)
        np.testing.assert_allclose(tau, expected, atol=1e-9 * max(1.0, np.abs(expected).max()))
        np.testing.assert_allclose(ctrl.theta_hat, theta, atol=1e-9)
        np.testing.assert_allclose(ctrl.h_hat[:3], h, atol=1e-9)


def test_jittery_dt_allocates_nothing_new(robots):
    """A measured dt that changes every step must not rebuild the mixing map."""
    robot = robots["panda"]
    reg = ai.Regressor(robot)
    ctrl = ai.AdaptiveInteractionController(reg, phase="contact")
    q = robot.reference_posture + 0.1
    args = (q, np.zeros(7), q + 0.01, np.zeros(7), np.zeros(7))
    # A different dt every step, warm-up included (ALLOCATION_WARM_UP untraced steps).
    _, peak = traced_allocation(lambda k: ctrl.step(*args, 1e-3 + 1e-7 * k))
    binding_bytes = 8 * (2 * robot.nv + 6 * robot.nv)  # two rnea torques, one Jacobian
    assert peak < binding_bytes + 2048


def test_excitation_report_separates_rest_from_exciting_motion(paper_robot):
    """Condition (12): holding still excites only gravity; a sum of sines excites more."""
    from adaptive_interaction.analysis.identification_metrics import excitation

    reg = ai.Regressor(paper_robot)
    rest = [(np.array([0.7, -1.6]), np.zeros(2), np.zeros(2))] * 50
    moving = ai.reference.ExcitingTrajectory.random(
        np.array([0.7, -1.6]), 20.0, amplitude=0.8, seed=1
    )
    samples = [moving.sample(t) for t in np.linspace(0, 20, 400)]
    still, excited = excitation(reg, rest), excitation(reg, samples)
    assert still["excited_combinations"] == 2  # one pose: its two gravity torques only
    assert excited["excited_combinations"] == 9
    assert 0 < excited["smallest_excitation"] <= 1.0


@pytest.mark.parametrize(
    ("call", "error", "message"),
    [
        (lambda c, r: ai.AdaptiveInteractionController("x"), ai.InvalidArgument,
         "regressor: expected an adaptive_interaction Regressor, got str"),
        (lambda c, r: ai.AdaptiveInteractionController(r, gains=3), ai.InvalidArgument,
         "gains: expected an adaptive_interaction Gains, got int"),
        (lambda c, r: ai.AdaptiveInteractionController(r, safeguards=3), ai.InvalidArgument,
         "safeguards: expected an adaptive_interaction Safeguards, got int"),
        (lambda c, r: ai.AdaptiveInteractionController(r, parametrization="bogus"),
         ai.InvalidArgument,
         r"parametrization: expected one of \('euclidean', 'log-cholesky'\), got 'bogus'"),
        (lambda c, r: ai.AdaptiveInteractionController(r, initial_wrench=[1, 2]),
         ai.InvalidArgument, r"initial_wrench: expected a vector of shape \(6,\)"),
        (lambda c, r: c.step(*_REST, 0.0), ai.InvalidArgument, "dt: expected a number > 0"),
        (lambda c, r: c.step(*_REST, 0), ai.InvalidArgument, "dt: expected a number > 0, got 0"),
        (lambda c, r: c.step(*_REST, float("inf")), ai.NonFiniteValue, "dt: expected a finite"),
        (lambda c, r: c.step(*_REST, 0.5), ai.InvalidArgument,
         r"dt: expected a control period with Λ dt <= 0.5 \(here <= 0.05 s at Λ = 10 /s\), "
         "got 0.5"),
        (lambda c, r: c.set_gains(3), ai.InvalidArgument,
         "gains: expected an adaptive_interaction Gains, got int"),
        (lambda c, r: c.wrench_jacobian([1, 2, 3]), ai.InvalidArgument,
         r"q: expected a vector of shape \(2,\)"),
        (lambda c, r: c.check_observability(_REST[0], tolerance=-1), ai.InvalidArgument,
         "tolerance: expected a number > 0, got -1.0"),
        (lambda c, r: c.step(*_REST[:4], np.array([np.nan, 0.0]), DT), ai.NonFiniteValue,
         r"ddq_d: expected finite values, got \[nan 0.\]"),
    ],
)  # fmt: skip
def test_controller_messages_name_the_argument(paper_robot, call, error, message):
    reg = ai.Regressor(paper_robot)
    with pytest.raises(error, match=f"^{message}"):
        call(ai.AdaptiveInteractionController(reg), reg)


_REST = (np.array([0.3, -1.2]), np.zeros(2), np.array([0.3, -1.2]), np.zeros(2), np.zeros(2))


def test_the_period_bound_is_inclusive_and_int_steps_work(paper_robot):
    """``Λ dt ≤ 0.5``: dt = 0.05 s at Λ = 10 /s is accepted (10 × fl(0.05) rounds to 0.5);
    an int dt is a period; a changed dt is checked again."""
    ctrl = ai.AdaptiveInteractionController(ai.Regressor(paper_robot), gains=ai.Gains(lam=10.0))
    assert 10.0 * 0.05 == 0.5
    assert np.all(np.isfinite(ctrl.step(*_REST, 0.05)))
    with pytest.raises(ai.InvalidArgument, match="^dt: "):
        ctrl.step(*_REST, 0.06)
    fast = ai.AdaptiveInteractionController(ai.Regressor(paper_robot), gains=ai.Gains(lam=0.1))
    assert np.all(np.isfinite(fast.step(*_REST, 1)))  # Λ dt = 0.1


def test_a_period_that_is_not_a_number_is_refused_after_a_good_step(paper_robot):
    """The period's type is checked on every step, not only when its value changes: after
    a step of 1 ms, a 0-d array holding 1 ms is refused as the first step refuses it."""
    ctrl = ai.AdaptiveInteractionController(ai.Regressor(paper_robot), gains=ai.Gains(lam=10.0))
    ctrl.step(*_REST, 1e-3)
    with pytest.raises(ai.InvalidArgument, match="^dt: expected a real number, got array"):
        ctrl.step(*_REST, np.array(1e-3))


def test_default_gains_follow_the_estimated_wrench(paper_robot):
    """Without gains the controller takes ``Gains.for_robot(robot, wrench)`` for its own
    wrench selection (K_h has one entry per estimated component)."""
    reg = ai.Regressor(paper_robot)
    for wrench in (("fx",), ("fx", "fz")):
        ctrl = ai.AdaptiveInteractionController(reg, wrench=wrench)
        expected = ai.Gains.for_robot(paper_robot, wrench=wrench)
        np.testing.assert_array_equal(np.asarray(ctrl.gains.k_h), np.asarray(expected.k_h))
        np.testing.assert_array_equal(np.asarray(ctrl.gains.k_pi), np.asarray(expected.k_pi))


def test_log_cholesky_parametrization_is_used(paper_robot):
    """``parametrization="log-cholesky"`` adapts through the map: a step differs from the
    Euclidean law's, and set_gains/reset keep it (π̂ returns to π̂(0))."""
    reg = ai.Regressor(paper_robot)
    plain = ai.AdaptiveInteractionController(reg, gains=ai.Gains(k_pi=1e-2))
    mapped = ai.AdaptiveInteractionController(
        reg, gains=ai.Gains(k_pi=1e-2), parametrization="log-cholesky"
    )
    assert mapped.parametrization == "log-cholesky"
    rng = np.random.default_rng(1)
    state = (
        np.array([0.3, -1.2]),
        rng.normal(size=2),
        np.array([0.4, -1.0]),
        *rng.normal(size=(2, 2)),
    )
    plain.step(*state, DT)
    mapped.step(*state, DT)
    assert np.max(np.abs(plain.theta_hat - mapped.theta_hat)) > 1e-9
    mapped.set_gains(ai.Gains(k_pi=1e-3))
    mapped.step(*state, DT)
    mapped.reset()
    np.testing.assert_array_equal(mapped.theta_hat, reg.true_parameters())


def test_gains_keep_a_read_only_copy_of_their_arrays(paper_robot):
    """A ``Gains`` built from a caller's array is not changed when that array is, cannot be
    edited in place through ``ctrl.gains`` (the report would disagree with the torque and
    ``reset`` would restore the edit), and compares and hashes by value."""
    k_d = np.array([12.0, 14.0])
    gains = ai.Gains(k_d=k_d, k_pi=np.full(ai.Regressor(paper_robot).n_params, 2.0))
    k_d[0] = 0.0
    np.testing.assert_array_equal(gains.k_d, [12.0, 14.0])
    ctrl = ai.AdaptiveInteractionController(ai.Regressor(paper_robot), gains=gains)
    with pytest.raises(ValueError, match="read-only"):
        ctrl.gains.k_d[:] = 0.0
    same = ai.Gains(k_d=[12.0, 14.0], k_pi=gains.k_pi.tolist())
    assert gains == same and hash(gains) == hash(same)
    assert gains != ai.Gains(k_d=[12.0, 15.0], k_pi=gains.k_pi)
    assert ai.Gains.paper() == ai.Gains.paper()
    scalar = np.array(10.0)  # a 0-d array is copied too
    held = ai.Gains(k_d=scalar)
    scalar[...] = 99.0
    assert held.k_d == 10.0 and hash(held) == hash(ai.Gains(k_d=10.0))


@pytest.mark.parametrize("wrench", [("fx", "fz"), ("fz", "mx", "fx")])
def test_last_wrench_jacobian_is_the_steps_s_j(robots, wrench):
    """The monitors read ``S J`` of the step instead of computing it again: it must be
    ``wrench_jacobian`` at the step's measured ``q``, for contiguous and gathered rows."""
    robot = robots["panda"]
    ctrl = ai.AdaptiveInteractionController(ai.Regressor(robot), wrench=wrench, phase="contact")
    rng = np.random.default_rng(4)
    for _ in range(3):
        q, dq, _, _ = random_state(robot, rng)
        ctrl.step(q, dq, q + 0.01, np.zeros(7), np.zeros(7), DT)
        np.testing.assert_array_equal(ctrl.last_wrench_jacobian, ctrl.wrench_jacobian(q))


def test_a_failed_step_leaves_the_last_wrench_jacobian(robots):
    """With gathered rows (``fx, fz, my`` are not contiguous) a failed step gathers into
    the other buffer: ``last_wrench_jacobian`` stays that of the last step that succeeded."""
    robot = robots["panda"]
    ctrl = ai.AdaptiveInteractionController(ai.Regressor(robot), wrench=("fx", "fz", "my"))
    rng = np.random.default_rng(5)
    q, dq, _, _ = random_state(robot, rng)
    ctrl.step(q, dq, q + 0.01, np.zeros(7), np.zeros(7), DT)
    kept = ctrl.last_wrench_jacobian.copy()
    ctrl.theta_hat = np.full(ctrl.n_params, 1e300)
    other, _, _, _ = random_state(robot, rng)
    with pytest.raises(ai.NonFiniteTorque):
        ctrl.step(other, dq, other + 0.01, np.zeros(7), np.zeros(7), DT)
    np.testing.assert_array_equal(ctrl.last_wrench_jacobian, kept)


@pytest.mark.parametrize("parametrization", ["euclidean", "log-cholesky"])
def test_a_controller_refuses_to_be_copied(paper_robot, parametrization):
    """Its buffers are views of one another: a deep copy or a pickle would make separate
    arrays of them, and the copy's estimates would stop following its steps (measured: ĥ
    0.087 N off the original's after five steps on the Panda). Each copy is refused."""
    import copy
    import pickle

    ctrl = ai.AdaptiveInteractionController(
        ai.Regressor(paper_robot), parametrization=parametrization
    )
    for attempt in (copy.copy, copy.deepcopy, pickle.dumps):
        with pytest.raises(ai.errors.NotCopyable, match="views of one another"):
            attempt(ctrl)
    if parametrization == "log-cholesky":
        with pytest.raises(ai.errors.NotCopyable):
            copy.deepcopy(ai.dynamics.LogCholeskyMap(ai.Regressor(paper_robot)))
