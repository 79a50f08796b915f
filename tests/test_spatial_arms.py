"""The interaction experiment on 6- and 7-DOF arms, same code path as the paper's arm.

Targets (issue "Any URDF arm"): over the last second, true and estimated normal force
within 2 % of the set point, tangential estimate below 2 % of it, tangential path within
1 mm of the reference, joint errors below 1e-3 rad, no joint outside its limits.
"""

from __future__ import annotations

import itertools

import numpy as np
import pinocchio as pin
import pytest

import adaptive_interaction as ai
from adaptive_interaction.analysis.metrics import all_metrics
from adaptive_interaction.cli import main
from adaptive_interaction.reference import ClosedLoopIK

TABLE_SCENARIOS = ["panda-table", "ur5-table", "kinova-table", "xarm7-table"]


@pytest.fixture(scope="module", params=TABLE_SCENARIOS)
def table_run(request):
    scenario = ai.scenarios.get(request.param)
    log = ai.simulate(scenario)
    return scenario, log, all_metrics(log, scenario)


def test_table_task_meets_the_targets(table_run):
    scenario, log, m = table_run
    assert scenario.desired_force == 5.0
    assert m["final_force_error"] < 0.02
    assert m["final_estimate_error"] < 0.02
    assert m["final_tangential_estimate"] < 0.02 * scenario.desired_force
    assert m["task_tangential_path_error"] < 1e-3
    assert m["final_joint_error"] < 1e-3
    assert m["joint_limit_violation"] == 0.0
    # The tool really slid the whole stroke on the surface.
    stroke = np.linalg.norm(scenario.path.end - scenario.path.start)
    assert np.linalg.norm(log.x[-1] - log.x[0]) > 0.95 * stroke


def test_tool_orientation_is_held(table_run):
    scenario, log, _ = table_run
    robot = scenario.robot
    data = robot.model.createData()
    worst = 0.0
    for q in log.q_d[::250]:
        pin.framesForwardKinematics(robot.model, data, q)
        rotation = data.oMf[robot.tip_frame_id].rotation
        worst = max(worst, float(np.linalg.norm(pin.log3(scenario.tool_orientation @ rotation.T))))
    assert worst < 1e-3  # rad, CLIK error of the reference


def test_clik_reference_is_self_consistent(robots):
    """q̇_d is the rate of q_d and q̈_d the rate of q̇_d (semi-implicit Euler, exactly)."""
    scenario = ai.scenarios.get("panda-table")
    ik = ClosedLoopIK(scenario.robot, scenario.tool_orientation, posture=scenario.initial_guess)
    q0 = ik.solve(scenario.initial_guess, scenario.path.start)
    ik.reset(q0)
    dt = 1e-3
    samples = []
    for k in range(3000):
        x, v, a = scenario.path.sample(1.0 + k * dt)
        samples.append(ik.track(x, v, a, dt))
    for (q, dq, ddq), (q_next, dq_next, _) in itertools.pairwise(samples):
        np.testing.assert_allclose(dq_next, dq + dt * ddq, atol=1e-12)
        np.testing.assert_allclose(q_next, q + dt * dq_next, atol=1e-12)
    # And the tool follows the path: position error of the reference below 10 µm.
    errors = [
        np.abs(ik.tip_position(q) - scenario.path.sample(1.0 + k * dt)[0]).max()
        for k, (q, _, _) in enumerate(samples)
    ]
    assert max(errors) < 1e-5


def test_unreachable_targets_name_time_and_cause(robots):
    ik = ClosedLoopIK(robots["panda"])
    with pytest.raises(ai.UnreachableTarget, match="reference: target .* at t = 2.0000 s"):
        ik.solve(robots["panda"].reference_posture, np.array([2.0, 0.0, 0.3]), time=2.0)
    # A pose reachable only past a joint limit names the joint.
    ur5 = ClosedLoopIK(robots["ur5"], joint_margin=3.0)
    with pytest.raises(ai.UnreachableTarget, match=r"joint \w+ at .* leaves its limits"):
        ur5.solve(robots["ur5"].reference_posture, np.array([0.4, 0.1, 0.2]))


def test_user_urdf_from_the_command_line(tmp_path, capsys):
    share = ai.robot.example_robot_data_root()
    urdf = share / "example-robot-data/robots/ur_description/urdf/ur10_robot.urdf"
    out = tmp_path / "ur10"
    code = main(
        ["run", "--robot", str(urdf), "--tip-frame", "tool0", "--out", str(out), "--no-progress"]
    )
    assert code == 0
    metrics = (out / "metrics.json").read_text()
    assert '"scenario": "ur10_robot-task"' in metrics
    # A planar arm gets a task too (#12): exact IK on its plane, the in-plane forces.
    planar = ["run", "--robot", "paper_2dof", "--duration", "0.2", "--no-progress"]
    assert main([*planar, "--out", str(tmp_path / "planar")]) == 0
    assert '"name": "paper_2dof"' in (tmp_path / "planar" / "metrics.json").read_text()


def test_friction_from_the_urdf_reaches_plant_and_regressor(robots):
    for name in ("xarm7", "z1"):
        robot = robots[name]
        assert np.all(robot.model.damping > 0) and np.all(robot.model.friction > 0)
        regressor = ai.Regressor(robot)
        assert regressor.viscous_friction and regressor.coulomb_friction
        assert regressor.parameter_names[-1].endswith(".fc")


def test_full_wrench_estimation_on_a_redundant_arm():
    """All six components (S J is 6×7, full rank on the Panda): the forces as before, and
    the moments at the tip, which are truly zero for a point contact, vanish."""
    scenario = ai.scenarios.get("panda-table").replace(wrench=("fx", "fy", "fz", "mx", "my", "mz"))
    log = ai.simulate(scenario)
    m = all_metrics(log, scenario)
    assert m["final_estimate_error"] < 0.02
    assert m["final_estimation_error"] < 0.02
    final = log.t >= log.t[-1] - 1.0
    assert np.abs(log.h_hat[final, 3:]).max() < 0.01  # N m: under 1 % of 5 N × 0.2 m
