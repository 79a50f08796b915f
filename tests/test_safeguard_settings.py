"""The safeguards' settings: ``Safeguards.recommended``'s documented rule and defaults, and
the refusals of bad settings (each naming the argument, what was expected, what came)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import adaptive_interaction as ai
from adaptive_interaction.control.safeguards import Safeguards
from adaptive_interaction.errors import InvalidArgument


def test_recommended_box_contains_the_urdf_and_a_payload() -> None:
    """The true parameters, with and without a 2 kg payload, lie in the recommended box, and
    the torque limits are the URDF's efforts."""
    for name in ("paper_2dof", "panda", "ur5", "kinova", "xarm7", "z1"):
        robot = ai.load_robot(name)
        reg = ai.Regressor(robot)
        guard = Safeguards.recommended(reg, payload=2.0)
        lower, upper = np.asarray(guard.parameter_lower), np.asarray(guard.parameter_upper)
        for theta in (
            reg.true_parameters(),
            reg.parameters_of(robot.with_payload(2.0, center=[0, 0, 0.05]).model),
        ):
            assert np.all(theta >= lower) and np.all(theta <= upper), name
        np.testing.assert_array_equal(guard.torque_limit, robot.model.effortLimit)


def test_bad_safeguards_are_rejected(paper_regressor: ai.Regressor) -> None:
    with pytest.raises(InvalidArgument, match="safeguards.max_force"):
        Safeguards(max_force=-1.0)
    with pytest.raises(InvalidArgument, match="safeguards.torque_limit"):
        Safeguards(torque_limit=[1.0, 0.0])
    with pytest.raises(InvalidArgument, match="safeguards.dead_zone"):
        Safeguards(dead_zone=-0.1)
    with pytest.raises(InvalidArgument, match="safeguards.parameter_upper"):
        Safeguards(parameter_lower=[0.0, 1.0], parameter_upper=[1.0, 0.5])
    with pytest.raises(InvalidArgument, match="safeguards.parameter_lower"):
        ai.AdaptiveInteractionController(
            paper_regressor, safeguards=Safeguards(parameter_lower=np.zeros(3))
        )
    with pytest.raises(InvalidArgument, match="initial_parameters"):
        ai.AdaptiveInteractionController(
            paper_regressor,
            safeguards=Safeguards(parameter_lower=np.full(paper_regressor.n_params, 1e3)),
        )
    with pytest.raises(InvalidArgument, match="safeguards"):
        ai.AdaptiveInteractionController(paper_regressor, safeguards="on")  # type: ignore[arg-type]
    with pytest.raises(InvalidArgument, match="factor"):
        Safeguards.recommended(paper_regressor, factor=0.5)
    with pytest.raises(InvalidArgument, match="blend_time"):
        ai.AdaptiveInteractionController(paper_regressor).set_gains(ai.Gains(), blend_time=-1)


def test_recommended_box_is_the_documented_rule() -> None:
    """Each bound of :meth:`Safeguards.recommended` written out from its docstring, on the
    paper's arm (two bodies; viscous friction 0.5 and armature 0.267 per joint; efforts
    200 N m), with non-default factor and payload so that a swapped role shows."""
    robot = ai.load_robot("paper_2dof")
    reg = ai.Regressor(robot)
    factor, payload, max_force = 2.5, 1.5, 40.0
    guard = Safeguards.recommended(reg, max_force, factor, payload, dead_zone=0.01, leakage=0.2)
    model = robot.model
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    reach = max(np.linalg.norm(data.oMi[j].translation) for j in range(model.njoints))
    length = reach + 0.2
    truth = reg.true_parameters()
    lower, upper = np.asarray(guard.parameter_lower), np.asarray(guard.parameter_upper)
    for body in range(2):
        m = truth[10 * body]
        heaviest = factor * m + payload
        lo, up = lower[10 * body : 10 * body + 10], upper[10 * body : 10 * body + 10]
        assert (lo[0], up[0]) == pytest.approx((m / factor, heaviest), rel=1e-15)
        np.testing.assert_allclose(up[1:4], heaviest * length, rtol=1e-15)
        np.testing.assert_allclose(lo[1:4], -heaviest * length, rtol=1e-15)
        np.testing.assert_allclose(up[4:], heaviest * length**2, rtol=1e-15)
        np.testing.assert_array_equal(lo[[4, 6, 9]], 0.0)  # Ixx, Iyy, Izz
        np.testing.assert_allclose(lo[[5, 7, 8]], -heaviest * length**2, rtol=1e-15)
    np.testing.assert_array_equal(lower[20:], 0.0)
    np.testing.assert_allclose(upper[20:], factor * truth[20:], rtol=1e-15)
    assert guard.max_force == max_force
    assert guard.max_moment == pytest.approx(max_force * length, rel=1e-15)
    assert (guard.dead_zone, guard.leakage) == (0.01, 0.2)
    np.testing.assert_array_equal(guard.torque_limit, [200.0, 200.0])
    assert Safeguards.recommended(reg, torque_limits=False).torque_limit is None


def test_recommended_defaults_and_unlimited_joints() -> None:
    """Defaults: 100 N, factor 3, payload 2 kg, no dead zone or leakage; a joint with a zero
    entry gets ``[0, 1]``; efforts of 0 or inf are no limit (all of them: ``None``)."""
    robot = ai.load_robot("paper_2dof")
    reg = ai.Regressor(robot)
    guard = Safeguards.recommended(reg)
    m = reg.true_parameters()[0]
    assert guard.max_force == 100.0 and (guard.dead_zone, guard.leakage) == (0.0, 0.0)
    assert guard.parameter_upper[0] == pytest.approx(3.0 * m + 2.0, rel=1e-15)
    assert guard.parameter_lower[0] == pytest.approx(m / 3.0, rel=1e-15)
    robot.model.armature[:] = [0.0, 0.3]
    robot.model.effortLimit[:] = [0.0, 7.0]
    reg = ai.Regressor(robot)
    guard = Safeguards.recommended(reg, factor=2.0)
    names = reg.parameter_names
    upper = dict(zip(names, np.asarray(guard.parameter_upper), strict=True))
    assert upper["joint1.Ia"] == 1.0 and upper["joint2.Ia"] == pytest.approx(0.6, rel=1e-15)
    np.testing.assert_array_equal(guard.torque_limit, [np.inf, 7.0])
    robot.model.effortLimit[:] = [0.0, np.inf]
    assert Safeguards.recommended(ai.Regressor(robot)).torque_limit is None


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (
            lambda r: Safeguards.recommended("x"),
            "regressor: expected an adaptive_interaction.Regressor, got str",
        ),
        (
            lambda r: Safeguards.recommended(ai.Regressor(r.robot, base=True)),
            r"regressor: expected a full-parameter Regressor \(the box is per body; base "
            r"parameters mix bodies\), got a base-parameter regressor",
        ),
        (
            lambda r: Safeguards.recommended(r, factor=1.0),
            r"factor: expected a number > 1, got 1.0",
        ),
        (
            lambda r: Safeguards.recommended(r, factor=-1.0),
            r"factor: expected a number > 0",
        ),
        (
            lambda r: Safeguards.recommended(r, max_force=0.0),
            r"max_force: expected a number > 0",
        ),
        (
            lambda r: Safeguards.recommended(r, payload=-1.0),
            r"payload: expected a number >= 0",
        ),
        (
            lambda r: Safeguards.recommended(r, torque_limits=1),
            r"torque_limits: expected True or False, got 1",
        ),
        (
            lambda r: Safeguards(torque_limit=[[1.0]]),
            r"safeguards.torque_limit: expected a scalar or 1-D array without NaN, "
            r"got \[\[1.\]\]",
        ),
        (
            lambda r: Safeguards(parameter_lower=[np.nan, 1.0]),
            r"safeguards.parameter_lower: expected a scalar or 1-D array without NaN",
        ),
        (
            lambda r: Safeguards(torque_limit=["a"]),
            r"safeguards.torque_limit: expected a real array, got \['a'\]",
        ),
        (
            lambda r: Safeguards(torque_limit=[]),
            r"safeguards.torque_limit: expected strictly positive limits, got \[\]",
        ),
        (
            lambda r: Safeguards(parameter_lower=[0, 0], parameter_upper=[0, 0, 0]),
            r"safeguards.parameter_upper: expected a scalar or the lower bounds' shape "
            r"\(2,\), got shape \(3,\)",
        ),
        (
            lambda r: Safeguards(leakage=-1),
            r"safeguards.leakage: expected a number >= 0, got -1.0",
        ),
        (
            lambda r: Safeguards(dead_zone=-1),
            r"safeguards.dead_zone: expected a number >= 0, got -1.0",
        ),
        (
            lambda r: ai.AdaptiveInteractionController(
                r, safeguards=Safeguards(torque_limit=[1.0, 2, 3])
            ),
            r"safeguards.torque_limit: expected a scalar or shape \(2,\), got shape "
            r"\(3,\)",
        ),
        (
            lambda r: ai.AdaptiveInteractionController(
                r, safeguards=Safeguards(parameter_upper=np.zeros(3))
            ),
            r"safeguards.parameter_upper: expected a scalar or shape \(24,\), got "
            r"shape \(3,\)",
        ),
        (
            lambda r: ai.AdaptiveInteractionController(
                r, safeguards=Safeguards(parameter_upper=np.zeros(24))
            ),
            r"initial_parameters: expected values within the safeguards' bounds, "
            r"got \['link1.m', ",
        ),
    ],
)
def test_safeguard_messages_name_the_argument_what_was_expected_and_what_came(
    paper_regressor: ai.Regressor, make, message
) -> None:
    with pytest.raises(InvalidArgument, match=f"^{message}"):
        make(paper_regressor)


def test_a_step_toward_a_target_stays_in_the_box() -> None:
    """``toward`` moves from a point in the box to a target outside along the segment, as
    far as the box allows: the first bound the step meets stops it (here the second
    coordinate's, at 0.5 of the way); a target inside is reached; from outside, no move."""
    import numpy as np

    from adaptive_interaction.control import Safeguards

    box = Safeguards(parameter_lower=[-1.0, -1.0], parameter_upper=[1.0, 1.0])
    np.testing.assert_allclose(box.toward([0.0, 0.0], [1.0, 2.0]), [0.5, 1.0], rtol=1e-15)
    np.testing.assert_allclose(box.toward([0.0, 0.0], [0.5, -0.5]), [0.5, -0.5], rtol=1e-15)
    np.testing.assert_allclose(box.toward([2.0, 0.0], [3.0, 0.0]), [2.0, 0.0], rtol=1e-15)
