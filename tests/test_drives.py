"""Drives that are not exact: the fault on both plants, the drive gains identified with the
parameters, their compensation, the error bar they widen and the warning when a set point
cannot be sensed."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.analysis.metrics import contact_metrics, normal_component
from adaptive_interaction.analysis.variant import NOMINAL, Variant, apply_variant
from adaptive_interaction.cli.main import main
from adaptive_interaction.control import DriveCompensation
from adaptive_interaction.dynamics import Regressor
from adaptive_interaction.errors import (
    DriveGainsUnidentified,
    InfeasibleForce,
    InvalidArgument,
)
from adaptive_interaction.estimation import IdentificationSamples, guarded_identification
from adaptive_interaction.estimation.drive_gains import (
    DEFAULT_TORQUE_ACCURACY,
    augmented_covariance,
    scale_free_basis,
)
from adaptive_interaction.simulation import DriveError, Recorder, build_controller, build_plant
from adaptive_interaction.simulation.model_bound_monitor import ModelBoundMonitor

# The one-phase paper arm warns at the default accuracy; the tests that check it catch it.
pytestmark = pytest.mark.filterwarnings("ignore::adaptive_interaction.errors.InfeasibleForce")


def with_drives(scenario: ai.Scenario, drives: DriveError) -> ai.Scenario:
    return scenario.replace(faults=dataclasses.replace(scenario.faults, drive_error=drives))


def final_means(log: ai.Log, scenario: ai.Scenario) -> tuple[float, float]:
    """Mean true normal force and mean ``n·(ĥ − h)`` over the last second [N]."""
    final = log.t >= log.t[-1] - 1.0
    normal = scenario.task.contact.normal
    true = normal_component(log.h[final], normal)
    estimate = normal_component(log.h_hat[final], normal)
    return float(np.mean(true)), float(np.mean(estimate - true))


# --- the fault --------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("settings", "field"),
    [
        ({"gains": (1.0, 0.0)}, "drive_error.gains"),
        ({"gains": (1.0, math.nan)}, "drive_error.gains"),
        ({"gains": ()}, "drive_error.gains"),
        ({"ripple": 0.5}, "drive_error.ripple"),
        ({"ripple": -0.01}, "drive_error.ripple"),
        ({"ripple_frequency": -1.0}, "drive_error.ripple_frequency"),
    ],
)
def test_drive_error_refuses_bad_settings(settings: dict, field: str) -> None:
    with pytest.raises(InvalidArgument, match=field):
        DriveError(**settings)


def test_drive_error_sizes_are_checked_against_the_arm() -> None:
    scenario = with_drives(ai.scenarios.get("paper"), DriveError(gains=(1.0, 1.0, 1.0)))
    with pytest.raises(InvalidArgument, match="drive_error.gains.*1 or 2 entries"):
        ai.simulate(scenario.replace(task_duration=0.01))
    with pytest.raises(InvalidArgument, match="faults.drive_error"):
        ai.simulation.Faults(drive_error=(1.02, 0.98))  # type: ignore[arg-type]


def test_delivered_torque_follows_gain_and_ripple() -> None:
    drives = DriveError(
        gains=(1.02, 0.97), ripple=(0.01, 0.02), ripple_frequency=(3.0, 5.0), ripple_phase=0.2
    )
    q, command = np.array([0.3, -1.1]), np.array([4.0, -2.5])
    expected = (
        np.array([1.02, 0.97])
        * (1.0 + np.array([0.01, 0.02]) * np.sin(np.array([3.0, 5.0]) * q + 0.2))
        * command
    )
    # The same operations in another order: equal to a few ulps.
    np.testing.assert_allclose(drives.delivered(command, q), expected, rtol=1e-14)
    assert DriveError.alternating(0.02, 3).gains == (1.02, 0.98, 1.02)
    np.testing.assert_array_equal(DriveError(gains=1.01).factors(q, 2), [1.01, 1.01])


@pytest.mark.parametrize("engine", ["pinocchio", "mujoco"])
def test_the_plant_moves_under_the_delivered_torque(engine: str) -> None:
    """Replaying the logged command through the drives' factors on a fresh plant gives the
    logged motion: the same plant, the same operations in the same order on one machine,
    so the same numbers (a tolerance of 1e-12 rad only guards against a reordering)."""
    if engine == "mujoco":
        pytest.importorskip("mujoco")
    drives = DriveError(gains=(1.03, 0.96), ripple=0.02, ripple_frequency=4.0)
    scenario = with_drives(ai.scenarios.get("paper").replace(plant=engine), drives)
    scenario = scenario.replace(task_duration=0.2)
    log = ai.simulate(scenario)
    plant = build_plant(scenario)
    plant.reset(log.q[0])
    for k in range(len(log.t) - 1):
        plant.step(drives.delivered(log.tau[k], log.q[k]), log.t[k + 1] - log.t[k])
        np.testing.assert_allclose(plant.q, log.q[k + 1], rtol=0, atol=1e-12)
    exact = ai.simulate(scenario.replace(faults=ai.simulation.Faults()))
    assert np.max(np.abs(exact.q[-1] - log.q[-1])) > 1e-6  # the fault acts


# --- the identification -----------------------------------------------------------------


def synthetic_samples(
    gains: np.ndarray, *, still_joint: int | None = None, robot: ai.Robot | None = None
) -> tuple:
    """Random states of the paper arm, the torque its model needs, and the commands that
    drives of ``gains`` turn into it (exact data: no noise, no filter)."""
    robot = ai.load_robot("paper_2dof") if robot is None else robot
    regressor = Regressor(robot)
    rng = np.random.default_rng(3)
    n, nv = 600, robot.nv
    q, dq, ddq = (rng.uniform(-2.0, 2.0, (n, nv)) for _ in range(3))
    if still_joint is not None:
        q[:, still_joint], dq[:, still_joint], ddq[:, still_joint] = 0.4, 0.0, 0.0
    pi = regressor.true_parameters()
    Y = np.zeros((nv, regressor.n_params))
    needed = np.zeros((n, nv))
    for k in range(n):
        regressor.evaluate(q[k], dq[k], dq[k], ddq[k], Y)
        needed[k] = Y @ pi
    samples = IdentificationSamples(
        q=q,
        dq=dq,
        ddq=ddq,
        tau=needed / gains,
        t=np.arange(n) * 1e-2,
        cutoff=10.0,
        stride=1,
        independent_stride=1,
        lag=0,
        coulomb=None,
    )
    return regressor, samples, pi


@pytest.mark.parametrize("gains", [(1.03, 0.97), (1.05, 1.01)])
def test_known_drive_gains_are_identified_up_to_their_common_scale(gains: tuple) -> None:
    """Exact data: the gains relative to their mean (the scale no motion shows) to 1e-9,
    the rounding of a least-squares solve of this conditioning."""
    true = np.array(gains)
    regressor, samples, pi = synthetic_samples(true)
    prior = pi * 1.2
    result = guarded_identification(regressor, samples, prior, torque_accuracy=0.05)
    assert result.accepted
    assert result.drive_gains is not None
    np.testing.assert_allclose(result.drive_gains, true / np.mean(true), rtol=0, atol=1e-9)
    assert (
        result.covariance is not None
        and result.covariance.shape == (result.base_covariance.shape[0] + 2,) * 2
    )
    # Without a stated accuracy the drives are taken as exact and not fitted.
    plain = guarded_identification(regressor, samples, prior)
    assert plain.drive_gains is None and plain.drive_deviation is None


def test_gains_the_motion_does_not_show_are_reported_not_used() -> None:
    """With the elbow still, its torque is its link's gravity, a column the parameters
    already hold: its gain is not identifiable, and the fit knows of it only its prior
    (κ = N z with z of standard deviation 0.05 on two joints: 0.05 / √2 per joint)."""
    regressor, samples, pi = synthetic_samples(np.array([1.03, 0.97]), still_joint=1)
    result = guarded_identification(regressor, samples, pi * 1.2, torque_accuracy=0.05)
    assert result.drive_gains is None and not result.drives_identified
    assert result.drive_deviation is not None
    # (to 1 %: the data add nothing there but the rounding of weights of ~1e6 / N m)
    np.testing.assert_allclose(result.drive_deviation, 0.05 / np.sqrt(2.0), rtol=0.01)


def test_the_common_scale_enters_the_covariance_along_the_null_direction() -> None:
    base, drives = np.diag([1.0, 2.0]), 1e-4 * np.eye(2)
    direction = np.array([3.0, 4.0, 1.01, 0.99])
    covariance = augmented_covariance(base, drives, None, direction, 0.04)
    expected = np.zeros((4, 4))
    expected[:2, :2], expected[2:, 2:] = base, drives
    expected += 0.04**2 / 2 * np.outer(direction, direction)
    np.testing.assert_allclose(covariance, expected, rtol=1e-15)
    basis = scale_free_basis(3)
    np.testing.assert_allclose(basis.T @ basis, np.eye(2), atol=1e-15)
    np.testing.assert_allclose(np.ones(3) @ basis, 0.0, atol=1e-15)


def test_drive_compensation_divides_by_the_gains() -> None:
    drives = DriveCompensation([1.02, 0.98])
    np.testing.assert_allclose(drives.command(np.array([1.02, -0.98])), [1.0, -1.0], rtol=1e-15)
    for bad in ([1.0, 0.0], [1.0, math.inf], [[1.0]]):
        with pytest.raises(InvalidArgument, match="gains"):
            DriveCompensation(bad)


# --- the error bar and the warning ------------------------------------------------------


def test_the_paper_arm_warns_that_its_set_point_cannot_be_sensed() -> None:
    """A 14 kg elbow motor and a 0.8 N set point: at the default accuracy the drives' error
    bar is tens of newtons, and the run says so before the task, naming both numbers and,
    as the run has no free phase, an identification first among the remedies."""
    scenario = ai.scenarios.get("paper").replace(task_duration=0.05)
    advice = r"normal force is .* N.*0\.8 N.*run paper-adaptive where it is registered"
    with pytest.warns(InfeasibleForce, match=advice):
        ai.simulate(scenario)
    with warnings.catch_warnings():
        warnings.simplefilter("error", InfeasibleForce)
        ai.simulate(scenario.replace(torque_accuracy=0.0))  # exact drives stated: silent
    assert ai.scenarios.get("paper").estimation.torque_accuracy == DEFAULT_TORQUE_ACCURACY


def test_the_bound_covers_what_inexact_drives_do_to_the_estimate() -> None:
    """±2 % drives on the one-phase paper arm: the tool never touches while the estimate
    reads several newtons; that error lies inside the reported bound (the drives' term of
    the model bound), not outside it as a stiction bound alone would leave it."""
    scenario = with_drives(ai.scenarios.get("paper"), DriveError.alternating(0.02, 2))
    with pytest.warns(InfeasibleForce):
        log = ai.simulate(scenario)
    force, bias = final_means(log, scenario)
    metrics = contact_metrics(log, scenario)
    assert force < 0.1 * scenario.task.desired_force  # measured: 0.000 N
    assert abs(bias) > 4.0 * scenario.task.desired_force  # measured: 4.86 N
    assert abs(bias) <= metrics["final_error_bound"]
    exact = scenario.replace(torque_accuracy=0.0)
    exact_metrics = contact_metrics(ai.simulate(exact), exact)
    assert abs(bias) > exact_metrics["final_error_bound"]


@pytest.mark.slow
@pytest.mark.parametrize("name", ["paper-adaptive", "panda-table-adaptive", "ur5-table-adaptive"])
def test_identified_drives_hold_the_force_within_two_percent(name: str) -> None:
    """±2 % drives (alternating over the joints): the fit finds them, the commands are
    compensated, and the true force holds within 2 % of h_d over the last second (measured:
    0.03 %, 0.14 %, 0.02 %; before: 31 %, 2.1 %, 1.7 % off)."""
    scenario = ai.scenarios.get(name)
    scenario = with_drives(scenario, DriveError.alternating(0.02, scenario.robot.nv))
    log = ai.simulate(scenario)
    force, bias = final_means(log, scenario)
    assert abs(force - scenario.task.desired_force) < 0.02 * scenario.task.desired_force
    assert abs(bias) <= contact_metrics(log, scenario)["final_error_bound"]
    # The gains it compensated, in the log: the drawn ones up to their common scale, each
    # within 3 of its reported standard deviations plus 1e-3 (the bias the zero-phase
    # filter left in the Kinova's gains with exact drives; the Panda's wrist, with the
    # smallest torques, is known to 3e-3).
    gains = np.array(log.metadata["drive_gains"])
    deviation = np.array(log.metadata["drive_deviation"])
    true = np.array(scenario.faults.drive_error.gains)
    assert np.all(np.abs(gains - true / np.mean(true)) <= 3.0 * deviation + 1e-3)


@pytest.mark.slow
def test_a_common_drive_error_stays_inside_the_bound() -> None:
    """Both drives 3 % strong: no motion shows a common scale, so the force is off by about
    that much, and the bound (the scale's term, accuracy / √nv) covers it."""
    scenario = with_drives(ai.scenarios.get("paper-adaptive"), DriveError(gains=1.03))
    log = ai.simulate(scenario)
    force, bias = final_means(log, scenario)
    assert 0.01 < abs(force / scenario.task.desired_force - 1.0) < 0.05
    assert abs(bias) <= contact_metrics(log, scenario)["final_error_bound"]


def test_a_run_says_when_the_drives_are_not_identifiable() -> None:
    """The fit of the still-elbow motion above, handed to a run's model bound: it warns,
    naming the deviations, and bounds by the stated accuracy."""
    scenario = ai.scenarios.get("paper")
    regressor, samples, pi = synthetic_samples(np.array([1.0, 1.0]), still_joint=1)
    unidentified = guarded_identification(regressor, samples, pi * 1.2, torque_accuracy=0.05)
    assert unidentified.covariance is not None  # the stated accuracy, for the bound
    ctrl = build_controller(scenario)
    recorder = Recorder(10, {"nq": 2, "nv": 2, "n_params": ctrl.n_params})
    named = r"drives' gains: fitted .* standard deviations \[0\.035 0\.035\]"
    with pytest.warns(DriveGainsUnidentified, match=named):
        ModelBoundMonitor(scenario, ctrl, recorder).identified(unidentified, 5)


# --- campaigns and the command line -----------------------------------------------------


def test_campaigns_draw_drive_errors_and_state_their_accuracy() -> None:
    scenario = ai.scenarios.get("panda-table")
    perturbed = apply_variant(scenario, Variant.draw(4, 0))
    gains = np.array(perturbed.faults.drive_error.gains)
    assert gains.shape == (7,)
    assert np.all(np.abs(gains - 1.0) <= NOMINAL["drive_error"]) and np.ptp(gains) > 0
    assert perturbed.estimation.torque_accuracy == pytest.approx(
        NOMINAL["drive_error"] / math.sqrt(3)
    )


@pytest.mark.parametrize(
    ("flags", "named"),
    [
        (["--drive-error", "1.02,0.98,1.0"], "--drive-error"),
        (["--drive-error", "two"], "--drive-error"),
        (["--torque-accuracy", "-0.1"], "--torque-accuracy"),
    ],
)
def test_the_command_line_refuses_bad_drive_options(
    flags: list[str], named: str, capsys: pytest.CaptureFixture, tmp_path: object
) -> None:
    assert main(["run", "paper", "--out", str(tmp_path), *flags]) == 2
    assert named in capsys.readouterr().err


@pytest.mark.parametrize(
    "flags",
    [["--drive-error", "2"], ["--torque-accuracy", "-1"], ["--drive-error", "two"]],
)
def test_a_users_arm_is_refused_bad_drive_options_before_its_task_is_sized(
    flags: list[str], capsys: pytest.CaptureFixture, tmp_path: object
) -> None:
    """The sizing of ``--robot``'s task takes seconds: a bad number is refused before it."""
    urdf = ai.robot.example_robot_data_root() / "example-robot-data/robots"
    path = urdf / "ur_description/urdf/ur5_robot.urdf"
    assert main(["run", "--robot", str(path), "--out", str(tmp_path), *flags]) == 2
    captured = capsys.readouterr()
    assert flags[0] in captured.err and "sizing the task" not in captured.out + captured.err
