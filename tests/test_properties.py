"""Property-based tests (hypothesis) over the public API.

* Any finite input of the right shape gives a finite torque. "Finite" is bounded here by
  what a control loop can meet: joint values within ±10 rad, velocities ±50 rad/s,
  accelerations ±500 rad/s², periods in [1e-5, 0.1] s. Beyond that the torque itself
  overflows float64 on a large enough input, which is reported (NonFiniteTorque), never
  returned.
* Any malformed input (wrong shape, NaN/inf, wrong type, non-positive period) raises a
  library error naming the argument, and leaves the estimates untouched.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import adaptive_interaction as ai
from adaptive_interaction.control.safeguards import Safeguards
from adaptive_interaction.errors import AdaptiveInteractionError, InvalidArgument

PROFILE = settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)

#: Single steps with gains chosen for the equations, not for the arm's inertia (the
#: warning is for closed loops: tests/test_gain_changes.py).
pytestmark = pytest.mark.filterwarnings("ignore::adaptive_interaction.errors.DivergingDamping")


def _finite(n: int, bound: float) -> st.SearchStrategy[np.ndarray]:
    return hnp.arrays(
        np.float64, n, elements=st.floats(-bound, bound, allow_nan=False, allow_infinity=False)
    )


@pytest.fixture(scope="module", params=["paper_2dof", "panda"])
def regressor(request: pytest.FixtureRequest) -> ai.Regressor:
    return ai.Regressor(ai.load_robot(request.param))


_BASE: dict[str, ai.Regressor] = {}


def _base(regressor: ai.Regressor) -> ai.Regressor:
    """The base-parameter regressor of the same robot (built once: one QR)."""
    name = regressor.robot.name
    if name not in _BASE:
        _BASE[name] = ai.Regressor(regressor.robot, base=True)
    return _BASE[name]


@st.composite
def _inputs(draw: st.DrawFn, nv: int) -> tuple[np.ndarray, ...]:
    return (
        draw(_finite(nv, 10.0)),
        draw(_finite(nv, 50.0)),
        draw(_finite(nv, 10.0)),
        draw(_finite(nv, 50.0)),
        draw(_finite(nv, 500.0)),
    )


@PROFILE
@given(data=st.data())
def test_finite_inputs_give_finite_torques(regressor: ai.Regressor, data: st.DataObject) -> None:
    nv = regressor.model.nv
    phase = data.draw(st.sampled_from(["free", "contact", "fixed", "identify"]))
    guarded = data.draw(st.booleans())
    option = data.draw(st.sampled_from(["euclidean", "log-cholesky", "base"]))
    if option == "base":
        guarded = False  # the parameter box is per body; base parameters mix bodies
    ctrl = ai.AdaptiveInteractionController(
        _base(regressor) if option == "base" else regressor,
        phase=phase,
        safeguards=Safeguards.recommended(regressor) if guarded else None,
        parametrization="log-cholesky" if option == "log-cholesky" else "euclidean",
    )
    for _ in range(3):
        inputs = data.draw(_inputs(nv))
        # Every period a step accepts: Λ dt <= 0.5 (Λ = 10 /s in the default gains).
        dt = data.draw(st.floats(1e-5, 0.05))
        tau = ctrl.step(*inputs, dt)
        assert tau.shape == (nv,) and np.all(np.isfinite(tau))
        assert np.all(np.isfinite(ctrl.theta_hat)) and np.all(np.isfinite(ctrl.h_hat))
        if guarded:
            assert np.all(np.abs(tau) <= np.asarray(ctrl.safeguards.torque_limit))


@st.composite
def _malformed(draw: st.DrawFn, nv: int) -> tuple[list[object], str]:
    """Valid inputs with one argument spoiled; returns the arguments and the spoiled name."""
    arguments: list[object] = [*draw(_inputs(nv)), 1e-3]
    names = ["q", "dq", "q_d", "dq_d", "ddq_d", "dt"]
    index = draw(st.integers(0, 5))
    if index == 5:
        arguments[5] = draw(
            st.sampled_from([0.0, -1e-3, float("nan"), float("inf"), "1ms", None, [1e-3]])
        )
    else:
        good = np.asarray(arguments[index])
        kind = draw(st.sampled_from(["nan", "inf", "short", "long", "matrix", "text"]))
        if kind in ("nan", "inf"):
            spoiled = good.copy()
            spoiled[draw(st.integers(0, nv - 1))] = np.nan if kind == "nan" else -np.inf
            arguments[index] = spoiled
        elif kind == "short":
            arguments[index] = good[:-1]
        elif kind == "long":
            arguments[index] = np.r_[good, 0.0]
        elif kind == "matrix":
            arguments[index] = np.tile(good, (2, 1))
        else:
            arguments[index] = ["a"] * nv
    return arguments, names[index]


@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")
@PROFILE
@given(data=st.data())
def test_malformed_inputs_raise_library_errors(
    regressor: ai.Regressor, data: st.DataObject
) -> None:
    nv = regressor.model.nv
    phase = data.draw(st.sampled_from(["free", "contact", "fixed", "identify"]))
    ctrl = ai.AdaptiveInteractionController(regressor, phase=phase)
    theta, h = ctrl.theta_hat, ctrl.h_hat
    arguments, name = data.draw(_malformed(nv))
    with pytest.raises(AdaptiveInteractionError) as caught:
        ctrl.step(*arguments)  # type: ignore[arg-type]
    assert isinstance(caught.value, (ValueError, LookupError))
    assert str(caught.value).startswith(f"{name}:")
    np.testing.assert_array_equal(ctrl.theta_hat, theta)
    np.testing.assert_array_equal(ctrl.h_hat, h)


@PROFILE
@given(data=st.data())
def test_regressor_of_finite_states_is_finite(regressor: ai.Regressor, data: st.DataObject) -> None:
    nv = regressor.model.nv
    q, dq, dq_r, _, ddq_r = data.draw(_inputs(nv))
    Y = regressor(q, dq, dq_r, ddq_r)
    assert Y.shape == (nv, regressor.n_params) and np.all(np.isfinite(Y))


_BAD_GAINS = st.sampled_from([0.0, -1.0, float("nan"), float("inf"), "fast", [1.0, -2.0], []])


@settings(max_examples=40, deadline=None)
@given(name=st.sampled_from(["k_d", "lam", "k_pi", "k_h"]), value=_BAD_GAINS)
def test_bad_gains_are_rejected(name: str, value: object) -> None:
    with pytest.raises(InvalidArgument, match=f"gains.{name}"):
        ai.Gains(**{name: value})  # type: ignore[arg-type]


@settings(max_examples=40, deadline=None)
@given(
    force=st.floats(allow_nan=True, allow_infinity=True),
    gain=st.floats(allow_nan=True, allow_infinity=True),
    shift=st.floats(1e-6, 1.0),
)
def test_force_loop_accepts_exactly_the_valid_settings(
    force: float, gain: float, shift: float
) -> None:
    valid = np.isfinite(force) and force >= 0 and np.isfinite(gain) and gain > 0
    if not valid:
        with pytest.raises(AdaptiveInteractionError):
            ai.ForceLoop([0, 0, -1], force, gain, shift)
        return
    loop = ai.ForceLoop([0, 0, -1], force, gain, shift)
    result = loop.update(np.zeros(6), np.zeros(6), 1e-3)
    assert np.isfinite(result) and abs(result) <= shift


@settings(max_examples=40, deadline=None)
@given(name=st.text(min_size=1, max_size=12).filter(lambda s: "/" not in s and "\x00" not in s))
def test_unknown_robot_names_raise_robot_not_found(name: str) -> None:
    if name in ai.robot.ROBOTS:
        return
    with pytest.raises(ai.errors.RobotNotFound):
        ai.load_robot(name)


@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_observer_and_detector_of_finite_inputs_are_finite(data: st.DataObject) -> None:
    """The momentum observer and the contact detector turn any finite input of the right
    shape into a finite estimate / a boolean; wrong shapes raise named library errors."""
    robot = ai.load_robot("paper_2dof")
    observer = ai.estimation.MomentumObserver(robot, gain=50.0)
    q0 = data.draw(_finite(2, 3.0))
    observer.reset(q0, np.zeros(2))
    for _ in range(3):
        h = observer.update(
            data.draw(_finite(2, 3.0)),
            data.draw(_finite(2, 10.0)),
            data.draw(_finite(2, 100.0)),
            1e-3,
        )
        assert np.all(np.isfinite(h))
    detector = ai.control.ContactDetector(
        [0, 0, -1], ai.control.ContactDetection(on_force=0.5, off_force=0.2, dwell_time=0.0)
    )
    wrench = data.draw(_finite(6, 1e6))
    # Out of contact, with no dwell: in contact exactly when n·ĥ = −ĥ_z exceeds on_force.
    assert detector.update(wrench, 1e-3) is bool(-wrench[2] > 0.5)
    with pytest.raises(InvalidArgument, match="h_hat"):
        detector.update(np.zeros(5), 1e-3)
    with pytest.raises(InvalidArgument, match="tau"):
        observer.update(q0, np.zeros(2), np.zeros(3), 1e-3)


def test_complex_and_boolean_inputs_are_refused(paper_robot):
    """Casting would drop an imaginary part or read True as 1 rad: refused, naming q."""
    ctrl = ai.AdaptiveInteractionController(ai.Regressor(paper_robot))
    zero = np.zeros(2)
    for bad in (np.array([0.1 + 1j, 0.2]), np.array([True, False])):
        with pytest.raises(ai.InvalidArgument, match="q: expected a real vector"):
            ctrl.step(bad, zero, zero, zero, zero, 1e-3)
    with pytest.raises(ai.InvalidArgument, match="got NoneType None"):
        ctrl.step(None, zero, zero, zero, zero, 1e-3)
