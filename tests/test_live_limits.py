"""The command limits and guards of a live run, the timing report and the model check."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from adaptive_interaction.errors import InvalidArgument, PlantMismatch, RobotUnreachable, SafetyStop
from adaptive_interaction.live import CommandLimits, Guards, TimingReport
from adaptive_interaction.live.fr3 import check_against_libfranka
from adaptive_interaction.live.franka import probe
from adaptive_interaction.live.timing import command_lags
from adaptive_interaction.robot import load_robot

LIMIT = np.array([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0])


def test_a_torque_step_is_rate_limited_as_libfranka_does() -> None:
    """A 50 N m step at 1000 N m/s and 1 ms rises 1 N m per cycle and arrives in 50
    cycles (libfranka's ``limitRate``: the change per period bounded by rate × period)."""
    limits = CommandLimits(LIMIT, rate=1000.0, period=1e-3)
    limits.reset(np.zeros(7))
    target, out, sent = np.full(7, 50.0), np.zeros(7), []
    target[4:] = 5.0
    for _ in range(60):
        sent.append(limits.apply(target, out).copy())
    sent = np.array(sent)
    steps = np.abs(np.diff(np.vstack([np.zeros(7), sent]), axis=0))
    assert steps.max() <= 1.0 + 1e-12  # 1000 N m/s × 1 ms
    assert np.allclose(sent[49, :4], 50.0) and np.allclose(sent[48, :4], 49.0)
    assert np.allclose(sent[4, 4:], 5.0)  # the small joints arrive after 5 cycles


def test_the_command_saturates_at_the_torque_limit() -> None:
    limits = CommandLimits(LIMIT, rate=1e9, period=1e-3)
    limits.reset(np.zeros(7))
    out = limits.apply(np.array([200.0, -200.0, 1.0, 0.0, 30.0, -30.0, 2.0]), np.zeros(7))
    assert np.array_equal(out, [87.0, -87.0, 1.0, 0.0, 12.0, -12.0, 2.0])


def test_the_rate_limit_starts_from_the_robots_current_command() -> None:
    """After ``reset(τ_now)`` the first command moves at most rate × period from it."""
    limits = CommandLimits(LIMIT, rate=1000.0, period=1e-3)
    limits.reset(np.full(7, 3.0))
    assert np.allclose(limits.apply(np.zeros(7), np.zeros(7)), 2.0)


def test_command_limits_refuse_non_positive_limits() -> None:
    with pytest.raises(InvalidArgument, match="torque_limit"):
        CommandLimits(np.array([1.0, 0.0]), 1000.0, 1e-3)


def test_the_guards_stop_a_fast_joint_and_a_tip_out_of_its_box() -> None:
    guards = Guards.around(np.array([[0.4, 0.0, 0.1], [0.5, 0.1, 0.1]]), 0.05, 1.0)
    guards.check(np.full(7, 0.9), np.array([0.45, 0.05, 0.1]), 0.0)
    with pytest.raises(SafetyStop, match="joint 3 moves at -1.5"):
        guards.check(np.array([0, 0, -1.5, 0, 0, 0, 0.0]), np.array([0.45, 0.05, 0.1]), 1.0)
    with pytest.raises(SafetyStop, match="left the workspace"):
        guards.check(np.zeros(7), np.array([0.45, 0.05, 0.2]), 1.0)


def test_missed_cycles_are_counted_from_the_robots_clock() -> None:
    """Gaps of 1, 3 and 2 ms: 2 + 1 missed cycles; the compute percentiles are the data's."""
    gaps = np.array([0.0, 1e-3, 3e-3, 1e-3, 2e-3, 1e-3])
    compute = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]) * 1e-4
    report = TimingReport.of(compute, gaps, 1e-3)
    assert report.missed == 3
    assert report.missed_per_10k == pytest.approx(1e4 * 3 / 9)
    assert report.compute_max == pytest.approx(6e-4)
    assert report.compute_p50 == pytest.approx(3.5e-4)


def test_the_command_lag_is_found_in_the_echoed_torque() -> None:
    """A robot that applies the command of two cycles before: a lag of 2 everywhere."""
    rng = np.random.default_rng(0)
    sent = rng.normal(size=(40, 7))
    applied = np.vstack([np.zeros((2, 7)), sent[:-2]])
    lags = command_lags(sent, applied)
    assert np.all(lags[5:] == 2)
    assert np.all(np.isnan(command_lags(sent, np.zeros((40, 7)))[5:]))  # no echo: unknown


def test_a_closed_port_is_refused_naming_the_host() -> None:
    with pytest.raises(RobotUnreachable, match="127.0.0.9"):
        probe("127.0.0.9", port=1337, timeout=1.0)


def _our_model(robot, q):  # type: ignore[no-untyped-def]
    model = robot.model.copy()
    model.armature[:] = 0.0
    data = model.createData()
    mass = pin.crba(model, data, q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    gravity = pin.computeGeneralizedGravity(model, data, q).copy()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    jacobian = pin.getFrameJacobian(model, data, robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED)
    return mass, gravity, jacobian


def test_the_model_check_names_the_worst_entry() -> None:
    """The same model passes; the largest gravity torque 10 % off (twice the 5 % tolerance)
    is refused, naming that entry."""
    robot = load_robot("panda")
    q = robot.reference_posture
    mass, gravity, jacobian = _our_model(robot, q)
    check_against_libfranka(robot, q, mass, gravity, jacobian)
    wrong, worst = gravity.copy(), int(np.argmax(np.abs(gravity)))
    wrong[worst] *= 1.1
    with pytest.raises(PlantMismatch, match=rf"gravity .* entry \({worst},\)"):
        check_against_libfranka(robot, q, mass, wrong, jacobian)


def test_a_live_loop_refuses_what_is_not_a_scenario_or_a_connection(tmp_path) -> None:  # type: ignore[no-untyped-def]
    import adaptive_interaction as ai
    from adaptive_interaction.live import LiveLoop

    with pytest.raises(InvalidArgument, match="scenario"):
        LiveLoop("paper", object(), tmp_path)  # type: ignore[arg-type]
    with pytest.raises(InvalidArgument, match=r"connection: expected a Connection \(with start"):
        LiveLoop(ai.scenarios.get("paper"), object(), tmp_path)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("arguments", "named"),
    [
        (["franka"], "host"),
        (["franka", "127.0.0.9", "--sim"], "host"),
        (["franka", "127.0.0.9", "--payload", "0.5"], "--payload"),
        (["franka", "--sim", "--force", "-1"], "--force"),
    ],
)
def test_the_franka_command_refuses_what_does_not_go_together(arguments, named, capsys) -> None:  # type: ignore[no-untyped-def]
    from adaptive_interaction.cli.main import main

    assert main(arguments) != 0
    assert named in capsys.readouterr().err
