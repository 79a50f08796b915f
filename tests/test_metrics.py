"""The metric functions on a small synthetic :class:`Log` whose every value is known.

The log is built by hand on the paper's scenario (dt = 1 ms, 6 s, final window = the last
1 s = rows 5000–5999, h_d = 0.8 N, k = 1000 N/m, n = −z, sliding while 1.5 s < t < 4.5 s),
with piecewise-constant signals, so each metric's expected value is a number worked out
below, not the metric's formula run again. A metric computed the wrong way (a mean for a
maximum, ``|mean − h_d|`` for the largest deviation, the wrong rows, the wrong axis) gives
another number. Tolerances: 1e-12 relative (sums of at most 6000 rounded values).
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.analysis import identification_metrics, metrics
from adaptive_interaction.simulation.log import Recorder

N = 6000  # rows: t = 0, 1 ms, …, 5.999 s
FINAL = slice(5000, N)  # t ≥ 5.999 − 1 + dt/2
SLIDE = slice(1400, 4601)  # covers every row of 1.5 s < t < 4.5 s, whatever their rounding
POSTURE = np.array([0.5, -1.0])
REL = 1e-12
# identification_metrics of the synthetic free phase below (fixed seeds, no simulation):
# measured on d8dfc6f (2026-12-15), deterministic arithmetic, so pinned to 1e-9 / 1e-6.
INITIAL_TORQUE_ERROR = 0.6181612315924678  # [N m]
SMALLEST_EXCITATION = 4.0752893007526865e-05
EXCITATION_CONDITION = 105484.03352968521


@pytest.fixture(scope="module")
def scenario() -> ai.Scenario:
    return ai.scenarios.get("paper")


def _normal_force(log_h: np.ndarray, rows: slice | int, value: float) -> None:
    log_h[rows, 2] = -value  # n = (0, 0, −1): n·f = −f_z


@pytest.fixture(scope="module")
def log(scenario: ai.Scenario) -> ai.Log:
    recorder = Recorder(N, {"nq": 2, "nv": 2, "n_params": 3})
    r = recorder.arrays
    r["t"][:] = np.arange(N) * scenario.dt
    h, h_hat = r["h"], r["h_hat"]
    # True force: none before row 250 (t = 0.25 s), then 0.8 N, a 1.2 N peak at row 1000
    # and 0.9 N at row 5500 (in the final window).
    _normal_force(h, slice(250, N), 0.8)
    _normal_force(h, 1000, 1.2)
    _normal_force(h, 5500, 0.9)
    # Estimate: equal to the truth, except 0.048 N high and 0.008 N tangential while
    # sliding, and in the final window alternately 0.82 and 0.78 N (mean 0.8 N: exactly
    # h_d, max deviation 0.02 N) with a 0.003 N tangential part (0.005 N in the last row).
    h_hat[:] = h
    h_hat[SLIDE, 2] -= 0.048
    h_hat[SLIDE, 1] = 0.008
    h_hat[5000:N:2, 2] = -0.82
    h_hat[5001:N:2, 2] = -0.78
    h_hat[FINAL, 0] = 0.003
    h_hat[N - 1, 0] = 0.005
    r["h_bound"][FINAL, 2] = 0.04
    r["h_bound"][:, 0] = 1.0  # tangential: not part of the normal stiction bound
    r["h_model_bound"][FINAL, 2] = 0.01
    r["h_model_bound"][N - 1, 2] = 1.01  # one row of 1.01 N among 1000 in the mean
    r["h_model_bound"][:, 1] = 1.0  # tangential: not part of the normal model bound
    # Joints: at the posture, errors 1 mrad in the final window (2 mrad once), 50 mrad once
    # early, joint 1 0.01 rad past its limit (π rounded to 3.14159) once.
    r["tau"][3000] = (-300.0, 50.0)  # joint1 1.5 times its 200 N m limit; joint2 inside
    r["q"][:] = POSTURE
    r["q_d"][:] = POSTURE
    r["q_d"][FINAL] += 0.001
    r["q_d"][5800, 1] = POSTURE[1] - 0.002
    r["q_d"][300, 0] = POSTURE[0] + 0.05
    r["q"][3000, 0] = r["q_d"][3000, 0] = 3.14159 + 0.01
    # Tip: penetration 0.808 mm in the final window (1 % over h_d/k = 0.8 mm); its
    # reference 0.3 mm away tangentially once, 1 cm away along n once (not counted).
    r["x"][:] = [0.3, 0.0, -0.3]
    r["x"][FINAL, 2] = -0.3 - 0.000808
    r["x_d"][:] = r["x"]
    r["x_d"][2000, 0] += 0.0003
    r["x_d"][2100, 2] += 0.01
    return recorder.finish({})


def test_contact_metrics_have_their_worked_out_values(scenario: ai.Scenario, log: ai.Log) -> None:
    m = metrics.contact_metrics(log, scenario)
    expected = {
        "final_normal_force": 0.8 + 0.1 / 1000,  # one row of 0.9 N among 1000
        "final_normal_estimate": 0.8,
        "final_force_error": 0.1 / 0.8,  # the largest deviation, not the mean's
        "final_estimate_error": 0.02 / 0.8,  # |mean − h_d| would be 0
        "final_estimation_error": 0.08 / 0.8,  # row 5500: 0.82 N estimated, 0.9 N true
        "final_tangential_estimate": 0.005,  # the maximum [N], not relative
        "final_stiction_bound": 0.04,
        "final_model_bound": 0.01 + 1.0 / 1000,
        # 0.82 and 0.78 in turn: ρ_1 = −1, so only the lag-0 term, 3 · 0.02 / √1000.
        "final_noise_bound": 3.0 * 0.02 / np.sqrt(1000),
        "final_error_bound": 0.04 + 0.01 + 1.0 / 1000 + 3.0 * 0.02 / np.sqrt(1000),
        "slide_normal_estimation_error": 0.048 / 0.8,
        "slide_tangential_estimation_error": 0.008 / 0.8,
        "final_tangential_estimation_error": 0.005 / 0.8,
        "final_joint_error": 0.002,
        "task_joint_error": 0.05,
        "final_penetration": 0.000808,
        "expected_penetration": 0.0008,
        "penetration_error": 0.01,
        "task_tangential_path_error": 0.0003,
        "time_to_contact": 0.25,
        "joint_limit_violation": 0.01,
        "peak_effort_fraction": 300.0 / 200.0,  # joint1's 300 N m once, on a 200 N m limit
        "task_peak_force": 1.2 / 0.8,
        "free_phase_contact_force": 0.0,
    }
    assert set(m) == set(expected)
    for key, value in expected.items():
        assert m[key] == pytest.approx(value, rel=1e-9, abs=1e-15), key  # 1e-9: x − x0 in m


def test_estimator_metrics_have_their_worked_out_values(scenario: ai.Scenario, log: ai.Log) -> None:
    m = metrics.estimator_metrics(log, scenario)
    # n·(ĥ − h): ±0.02 N in the final window except −0.08 N at row 5500; 0.048 N while
    # sliding (rows 1400–4600); 0 elsewhere; the first contact is row 250.
    assert m["steady_state_error"] == pytest.approx((999 * 0.02 + 0.08) / 1000 / 0.8, rel=REL)
    assert m["tangential_error"] == pytest.approx((999 * 0.003 + 0.005) / 1000, rel=REL)
    # Outside the 5 % band (0.04 N) last at row 5500: settled from row 5501.
    assert m["settling_time"] == pytest.approx(5.501 - 0.25, rel=REL)
    squares = 3201 * 0.048**2 + 999 * 0.02**2 + 0.08**2
    assert m["rms_error"] == pytest.approx(math.sqrt(squares / (N - 250)) / 0.8, rel=REL)
    wide = metrics.estimator_metrics(log, scenario, band=0.2)  # 0.16 N: never outside
    assert wide["settling_time"] == 0.0


def test_estimator_metrics_never_settled_and_never_touched(
    scenario: ai.Scenario, log: ai.Log
) -> None:
    h_hat = log.h_hat.copy()
    h_hat[-1, 2] -= 1.0  # outside the band on the last row: never settles
    m = metrics.estimator_metrics(log.__class__(**{**vars(log), "h_hat": h_hat}), scenario)
    assert math.isnan(m["settling_time"]) and math.isfinite(m["rms_error"])
    untouched = log.__class__(**{**vars(log), "h": np.zeros_like(log.h)})
    m = metrics.estimator_metrics(untouched, scenario)
    assert math.isnan(m["settling_time"]) and math.isnan(m["rms_error"])
    assert math.isnan(metrics.contact_metrics(untouched, scenario)["time_to_contact"])
    with pytest.raises(ai.InvalidArgument, match="^estimate: "):
        metrics.estimator_metrics(log, scenario, estimate="h")
    with pytest.raises(ai.InvalidArgument, match="^h_observer: "):
        metrics.estimator_metrics(log, scenario, estimate="h_observer")  # NaN: no observer


def test_all_metrics_add_the_run_identity(scenario: ai.Scenario, log: ai.Log) -> None:
    m = metrics.all_metrics(log, scenario)
    assert (m["scenario"], m["robot"]) == ("paper", "paper_2dof")
    assert (m["desired_force"], m["contact_stiffness"]) == (0.8, 1000.0)
    assert m["final_estimate_error"] == pytest.approx(0.025, rel=1e-9)
    assert "torque_error_reduction" not in m  # no free phase: no identification metrics


def test_free_phase_contact_force_is_the_largest_force_before_the_task(log: ai.Log) -> None:
    """With a free phase (2 s of motion, then approach and settle: 4 s in all) the rows
    before it ends are not the task: their largest ``‖f‖`` (the 1.2 N at row 1000) is
    reported, the task's peak excludes them and contact is there from the task's start."""
    free = ai.reference.ExcitingTrajectory.random(POSTURE, 2.0, amplitude=0.1, seed=0)
    scenario = ai.scenarios.get("paper").replace(free_motion=free)
    assert scenario.free_duration == pytest.approx(4.0, rel=REL)
    m = metrics.contact_metrics(log, scenario)
    assert m["free_phase_contact_force"] == pytest.approx(1.2, rel=REL)
    assert m["task_peak_force"] == pytest.approx(0.9 / 0.8, rel=REL)
    assert m["time_to_contact"] == pytest.approx(0.0, abs=1e-12)
    assert m["task_joint_error"] == pytest.approx(0.002, rel=REL)  # the 50 mrad is earlier


def test_normal_and_tangential_components_per_row() -> None:
    wrench = np.array([[3.0, 4.0, 0.0, 9, 9, 9], [0.0, 0.0, 2.0, 9, 9, 9]])
    normals = np.array([[1.0, 0, 0], [0, 0, -1.0]])
    np.testing.assert_allclose(metrics.normal_component(wrench, normals), [3.0, -2.0])
    np.testing.assert_allclose(metrics.tangential_norm(wrench, normals), [4.0, 0.0])
    np.testing.assert_allclose(metrics.normal_component(wrench, np.array([0, 1.0, 0])), [4, 0])
    np.testing.assert_allclose(metrics.tangential_norm(wrench, np.array([0, 1.0, 0])), [3, 2])


def test_joint_errors_use_the_configuration_difference() -> None:
    """On a continuous joint (cos, sin) the error is the angle from q to q_d, wrapped."""
    import pinocchio as pin

    robot = ai.load_robot("kinova")
    scenario = SimpleNamespace(robot=robot)  # joint_errors reads only the robot
    q = pin.neutral(robot.model)
    dq = np.zeros(robot.nv)
    dq[0] = 0.3
    q_d = pin.integrate(robot.model, q, dq)
    log = Recorder(2, {"nq": robot.nq, "nv": robot.nv, "n_params": 1}).finish({})
    log.q[:] = q
    log.q_d[:] = q_d
    errors = metrics.joint_errors(log, scenario)  # type: ignore[arg-type]
    np.testing.assert_allclose(errors, [dq, dq], atol=1e-12)


def _free_scenario() -> ai.Scenario:
    free = ai.reference.ExcitingTrajectory.random(POSTURE, 2.0, amplitude=0.1, seed=0)
    return ai.scenarios.get("paper").replace(free_motion=free)


def test_torque_prediction_error_is_the_rms_of_two_inverse_dynamics() -> None:
    """``‖Y (π̂ − π)‖`` RMS along a trajectory equals the RMS difference of RNEA on two
    models (the regressor is linear in π): here the URDF and the same arm with 0.3 kg more
    on link 2, checked against Pinocchio's RNEA directly."""
    import pinocchio as pin

    robot = ai.load_robot("paper_2dof")
    regressor = ai.Regressor(robot)
    heavier = robot.with_payload(0.3, center=[0.0, 0.0, 0.05])
    trajectory = ai.reference.ExcitingTrajectory.random(POSTURE, 3.0, amplitude=0.3, seed=2)
    error = identification_metrics.torque_prediction_error(
        regressor,
        regressor.parameters_of(heavier.model),
        regressor.true_parameters(),
        trajectory,
        samples=50,
    )
    data, data_heavy = robot.model.createData(), heavier.model.createData()
    squares = 0.0
    for t in np.linspace(0.0, 3.0, 50):
        q, dq, ddq = trajectory.sample(t)
        difference = pin.rnea(heavier.model, data_heavy, q, dq, ddq) - pin.rnea(
            robot.model, data, q, dq, ddq
        )
        squares += float(difference @ difference)
    assert error > 0.1  # 0.3 kg at ~0.5 m: newton-metres, not rounding
    assert error == pytest.approx(math.sqrt(squares / 50), rel=1e-9)  # two rounding paths
    zero = identification_metrics.torque_prediction_error(
        regressor, regressor.true_parameters(), regressor.true_parameters(), trajectory
    )
    assert zero == 0.0


def test_identification_metrics_on_a_log_with_known_estimates(log: ai.Log) -> None:
    """``π̂(0) = π + δ`` and, at the end of the free phase (row 3999: 4 s), ``π + δ/10``:
    the torque error is linear in ``π̂ − π``, so its reduction is exactly 10. The held-out
    trajectory's error and the excitation of the free-phase reference are pinned (pure
    arithmetic on fixed seeds; measured on d8dfc6f, 2026-12-15)."""
    scenario = _free_scenario()
    regressor = ai.Regressor(scenario.robot)
    truth = regressor.parameters_of(scenario.plant_model.model)
    delta = np.zeros(regressor.n_params)
    delta[10] = 0.2  # link 2's mass [kg]
    delta[20] = 0.1  # joint 1's viscous friction
    theta = np.tile(truth + delta, (N, 1))
    theta[3999:] = truth + delta / 10
    free = scenario.identification.free_motion
    rows = [free.sample(t) for t in log.t]
    q_d, dq_d, ddq_d = (np.array([r[i] for r in rows]) for i in range(3))
    changed = {**vars(log), "theta_hat": theta, "q_d": q_d, "dq_d": dq_d, "ddq_d": ddq_d}
    m = identification_metrics.identification_metrics(log.__class__(**changed), scenario)
    assert m["torque_error_reduction"] == pytest.approx(10.0, rel=1e-12)
    assert m["identified_torque_error"] == pytest.approx(m["initial_torque_error"] / 10, rel=1e-12)
    assert m["initial_torque_error"] == pytest.approx(INITIAL_TORQUE_ERROR, rel=1e-9)
    assert m["excited_combinations"] == 9.0  # the paper's 9 identifiable combinations
    assert m["smallest_excitation"] == pytest.approx(SMALLEST_EXCITATION, rel=1e-6)
    assert m["excitation_condition"] == pytest.approx(EXCITATION_CONDITION, rel=1e-6)
    assert identification_metrics.identification_metrics(log, ai.scenarios.get("paper")) == {}
    assert "torque_error_reduction" in metrics.all_metrics(log.__class__(**changed), scenario)


def test_excitation_counts_and_normalises_the_excited_combinations() -> None:
    """At rest only gravity is excited (2 torques at one pose); the normalised smallest
    eigenvalue lies in (0, 1]; the condition number is largest / smallest."""
    regressor = ai.Regressor(ai.load_robot("paper_2dof"))
    rest = identification_metrics.excitation(regressor, [(POSTURE, np.zeros(2), np.zeros(2))] * 20)
    assert rest["excited_combinations"] == 2.0
    assert 0.0 < rest["smallest_excitation"] <= 1.0
    assert rest["excitation_condition"] >= 1.0
    moving = ai.reference.ExcitingTrajectory.random(POSTURE, 10.0, amplitude=0.8, seed=1)
    samples = [moving.sample(t) for t in np.linspace(0, 10, 200)]
    m = identification_metrics.excitation(regressor, samples)
    assert m["excited_combinations"] == 9.0
    assert m["excitation_condition"] > 1.0


def test_curved_surface_metrics_use_the_local_normal(log: ai.Log) -> None:
    """On a sphere the force, penetration and tangential estimate are taken along the
    normal where the tip is (two tip positions, 0.3 rad and −0.2 rad from the apex), not
    along the apex's: 0.8 N along the local normal is 0.8 N, not 0.8 cos θ."""
    center, radius, depth = np.array([0.3, 0.0, -0.5]), 0.2, 0.0008
    sphere = ai.simulation.ContactSphere(center, radius, stiffness=1000.0)
    angle = np.where(np.arange(N) < 3000, 0.3, -0.2)
    outward = np.stack([np.sin(angle), np.zeros(N), np.cos(angle)], axis=1)
    tangent = np.stack([np.cos(angle), np.zeros(N), -np.sin(angle)], axis=1)
    x = center + (radius - depth) * outward
    h = np.zeros((N, 6))
    h[:, :3] = -0.8 * outward  # along the local normal into the sphere
    h_hat = h.copy()
    h_hat[:, :3] += 0.003 * tangent
    n_hat = -outward
    curved = log.__class__(
        **{**vars(log), "x": x, "x_d": x, "h": h, "h_hat": h_hat, "n_hat": n_hat}
    )
    scenario = ai.scenarios.get("paper").replace(contact=sphere)
    m = metrics.all_metrics(curved, scenario)
    assert m["final_normal_force"] == pytest.approx(0.8, rel=1e-12)
    assert m["final_estimate_error"] == pytest.approx(0.0, abs=1e-12)
    assert m["final_tangential_estimate"] == pytest.approx(0.003, rel=1e-9)
    assert m["final_penetration"] == pytest.approx(depth, rel=1e-9)
    assert m["penetration_error"] == pytest.approx(0.0, abs=1e-9)
    # |n|·|h_bound| per row: |n_x| · 1 N (the x bound) + |n_z| · 0.04 N, at −0.2 rad
    assert m["final_stiction_bound"] == pytest.approx(
        math.sin(0.2) + 0.04 * math.cos(0.2), rel=1e-12
    )
    assert m["final_surface_force_error"] == pytest.approx(0.0, abs=1e-12)  # surface metrics
    normals = metrics.true_normals(curved, scenario)
    np.testing.assert_allclose(normals, n_hat, atol=1e-15)


def test_joint_limit_violation_below_the_lower_limit(scenario: ai.Scenario, log: ai.Log) -> None:
    q = log.q.copy()
    q[10, 1] = -3.14159 - 0.02  # joint 2 below its lower limit
    below = log.__class__(**{**vars(log), "q": q})
    assert metrics.joint_limit_violation(below, scenario) == pytest.approx(0.02, rel=1e-9)


def test_estimator_metric_messages(scenario: ai.Scenario, log: ai.Log) -> None:
    with pytest.raises(ai.InvalidArgument, match=r"^estimate: expected 'h_hat' or 'h_observer'"):
        metrics.estimator_metrics(log, scenario, estimate="h")
    with pytest.raises(ai.InvalidArgument, match=r"got 'h'$"):
        metrics.estimator_metrics(log, scenario, estimate="h")
    with pytest.raises(
        ai.InvalidArgument,
        match=r"^h_observer: expected a logged estimate \(run with observer_gain\), got NaN$",
    ):
        metrics.estimator_metrics(log, scenario, estimate="h_observer")
