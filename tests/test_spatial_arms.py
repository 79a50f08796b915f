"""The interaction experiment on 6- and 7-DOF arms, same code path as the paper's arm.

Targets (any URDF arm): over the last second, true and estimated normal force
within 2 % of the set point, tangential estimate below 2 % of it, tangential path within
1 mm of the reference, joint errors below 1e-3 rad, no joint outside its limits.
"""

from __future__ import annotations

import itertools
import json
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import adaptive_interaction as ai
from adaptive_interaction.analysis.metrics import all_metrics
from adaptive_interaction.cli import main
from adaptive_interaction.reference import ClosedLoopIK

TABLE_SCENARIOS = ["panda-table", "ur5-table", "kinova-table", "xarm7-table"]
ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module", params=TABLE_SCENARIOS)
def table_run(request):
    scenario = ai.scenarios.get(request.param)
    log = ai.simulate(scenario)
    return scenario, log, all_metrics(log, scenario)


def test_table_task_meets_the_targets(table_run):
    scenario, log, m = table_run
    assert scenario.task.desired_force == 5.0
    assert m["final_force_error"] < 0.02
    assert m["final_estimate_error"] < 0.02
    assert m["final_tangential_estimate"] < 0.02 * scenario.task.desired_force
    assert m["task_tangential_path_error"] < 1e-3
    assert m["final_joint_error"] < 1e-3
    assert m["joint_limit_violation"] == 0.0
    # The tool really slid the whole stroke on the surface.
    stroke = np.linalg.norm(scenario.task.path.end - scenario.task.path.start)
    assert np.linalg.norm(log.x[-1] - log.x[0]) > 0.95 * stroke


#: What each table run achieves (deterministic: measured on 2ed027f, 2026-12-15), as
#: ``metric: (bound, measured)``; bounds 3× the measured value (rounded up), so a 3×
#: regression fails where the targets above (0.02, 1e-3: 100–10⁵× looser) would not.
#: ``overshoot`` is ``task_peak_force − 1`` (peak normal force over ``h_d``), and the time
#: to contact is pinned 2× either way (every table task touches at 0.251 s).
TABLE_PINS: dict[str, dict[str, tuple[float, float]]] = {
    "panda-table": {
        "final_force_error": (6.6e-06, 2.18e-06),
        "final_estimate_error": (7.2e-06, 2.38e-06),
        "final_estimation_error": (1.4e-06, 4.34e-07),
        "final_tangential_estimate": (3.4e-06, 1.11e-06),  # [N]
        "final_joint_error": (2.5e-08, 8.15e-09),  # [rad]
        "penetration_error": (1.2e-06, 3.96e-07),
        "slide_normal_estimation_error": (0.0073, 0.00241),
        "slide_tangential_estimation_error": (0.0046, 0.00151),
        "task_tangential_path_error": (0.0013, 0.000417),  # [m]
        "overshoot": (0.51, 0.167),
    },
    "ur5-table": {
        "final_force_error": (3e-05, 9.81e-06),
        "final_estimate_error": (2.7e-05, 8.92e-06),
        "final_estimation_error": (1.1e-05, 3.41e-06),
        "final_tangential_estimate": (1.5e-05, 4.67e-06),
        "final_joint_error": (2e-07, 6.64e-08),
        "penetration_error": (4.4e-06, 1.46e-06),
        "slide_normal_estimation_error": (0.026, 0.00846),
        "slide_tangential_estimation_error": (0.0071, 0.00236),
        "task_tangential_path_error": (0.00051, 0.000167),
        "overshoot": (0.76, 0.251),
    },
    "kinova-table": {
        "final_force_error": (2.4e-06, 7.79e-07),
        "final_estimate_error": (2.4e-06, 7.91e-07),
        "final_estimation_error": (4.6e-08, 1.51e-08),
        "final_tangential_estimate": (1.4e-07, 4.63e-08),
        "final_joint_error": (8.6e-09, 2.84e-09),
        "penetration_error": (5.1e-07, 1.67e-07),
        "slide_normal_estimation_error": (0.00052, 0.000171),
        "slide_tangential_estimation_error": (0.00059, 0.000194),
        "task_tangential_path_error": (0.00012, 3.85e-05),
        "overshoot": (0.43, 0.141),
    },
    "xarm7-table": {
        "final_force_error": (0.00031, 0.000103),
        "final_estimate_error": (6.7e-05, 2.23e-05),
        "final_estimation_error": (0.00027, 8.72e-05),
        "final_tangential_estimate": (0.0011, 0.000352),
        "final_joint_error": (3.5e-07, 1.14e-07),
        "penetration_error": (0.00015, 4.75e-05),
        "slide_normal_estimation_error": (0.19, 0.0618),
        "slide_tangential_estimation_error": (0.24, 0.0793),
        "task_tangential_path_error": (0.0017, 0.000564),
        "overshoot": (2.5, 0.805),
    },
}


def test_table_run_is_pinned_to_what_the_library_achieves(table_run):
    """Every key metric of the table run within 3× of what it measured (``TABLE_PINS``).

    Not marked slow: the runs are the module's ``table_run`` fixture, which the targets'
    test above already pays for in the fast suite (5–9 s each); the pins add no run."""
    scenario, _, m = table_run
    pins = TABLE_PINS[scenario.name]
    values = {**m, "overshoot": m["task_peak_force"] - 1.0}
    failed = {
        name: (values[name], bound, measured)
        for name, (bound, measured) in pins.items()
        if not values[name] < bound
    }
    assert not failed, f"{scenario.name}: (value, bound, measured) {failed}"
    assert 0.1255 < m["time_to_contact"] < 0.502  # [s] measured 0.251; 2× either way


#: The columns of docs/results.md's table of the table runs: metric and factor to the
#: quoted unit (% for the relative errors, N, mm, rad).
RESULTS_COLUMNS = (
    ("final_force_error", 100.0),
    ("final_estimate_error", 100.0),
    ("final_estimation_error", 100.0),
    ("final_tangential_estimate", 1.0),
    ("task_tangential_path_error", 1000.0),
    ("final_joint_error", 1.0),
)


def test_results_table_quotes_what_the_run_gives(table_run):
    """Each number of the scenario's row in docs/results.md is the measured value rounded to
    the digits it shows (half a unit of its last digit; the run is deterministic)."""
    scenario, _, m = table_run
    text = (ROOT / "docs" / "results.md").read_text()
    row = re.search(rf"^\| `{scenario.name}` \([^)]*\) \|(.*)\|$", text, flags=re.M)
    assert row is not None, f"docs/results.md has no row for {scenario.name}"
    cells = [cell.strip() for cell in row[1].split("|")]
    assert len(cells) == len(RESULTS_COLUMNS)
    for cell, (key, factor) in zip(cells, RESULTS_COLUMNS, strict=True):
        number = re.fullmatch(r"(\d+(?:\.(\d+))?(?:e(-?\d+))?)(?: (?:%|N|mm))?", cell)
        assert number is not None, cell
        decimals = len(number[2] or "") - int(number[3] or 0)
        measured = m[key] * factor
        assert abs(measured - float(number[1])) <= 0.5 * 10.0**-decimals * (1 + 1e-9), (
            scenario.name,
            key,
            cell,
            measured,
        )


def test_tool_orientation_is_held(table_run):
    scenario, log, _ = table_run
    robot = scenario.robot
    data = robot.model.createData()
    worst = 0.0
    for q in log.q_d[::250]:
        pin.framesForwardKinematics(robot.model, data, q)
        rotation = data.oMf[robot.tip_frame_id].rotation
        worst = max(
            worst, float(np.linalg.norm(pin.log3(scenario.task.tool_orientation @ rotation.T)))
        )
    assert worst < 1e-3  # rad, CLIK error of the reference


def test_clik_reference_is_self_consistent(robots):
    """q̇_d is the rate of q_d and q̈_d the rate of q̇_d (semi-implicit Euler, exactly)."""
    scenario = ai.scenarios.get("panda-table")
    ik = ClosedLoopIK(
        scenario.robot, scenario.task.tool_orientation, posture=scenario.task.initial_guess
    )
    q0 = ik.solve(scenario.task.initial_guess, scenario.task.path.start)
    ik.reset(q0)
    dt = 1e-3
    samples = []
    for k in range(3000):
        x, v, a = scenario.task.path.sample(1.0 + k * dt)
        samples.append(ik.track(x, v, a, dt))
    for (q, dq, ddq), (q_next, dq_next, _) in itertools.pairwise(samples):
        np.testing.assert_allclose(dq_next, dq + dt * ddq, atol=1e-12)
        np.testing.assert_allclose(q_next, q + dt * dq_next, atol=1e-12)
    # And the tool follows the path: position error of the reference below 10 µm.
    errors = [
        np.abs(ik.tip_position(q) - scenario.task.path.sample(1.0 + k * dt)[0]).max()
        for k, (q, _, _) in enumerate(samples)
    ]
    assert max(errors) < 1e-5


def test_unreachable_targets_name_time_and_cause(robots):
    ik = ClosedLoopIK(robots["panda"])
    with pytest.raises(ai.errors.UnreachableTarget, match="reference: target .* at t = 2.0000 s"):
        ik.solve(robots["panda"].reference_posture, np.array([2.0, 0.0, 0.3]), time=2.0)
    # A pose reachable only past a joint limit names the joint.
    ur5 = ClosedLoopIK(robots["ur5"], joint_margin=3.0)
    with pytest.raises(ai.errors.UnreachableTarget, match=r"joint \w+ at .* leaves its limits"):
        ur5.solve(robots["ur5"].reference_posture, np.array([0.4, 0.1, 0.2]))


@pytest.mark.slow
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
    # A planar arm gets a task too: exact IK on its plane, the in-plane forces.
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
    # What docs/results.md quotes of this run (measured 0.00028 % and 5.2e-7 N m).
    quoted = (ROOT / "docs" / "results.md").read_text()
    assert "the force estimate is then within 0.0003 % over the last" in quoted
    assert "the moment estimates stay below 1e-6 N·m there" in quoted
    assert abs(100 * m["final_estimate_error"] - 0.0003) <= 0.00005
    assert np.abs(log.h_hat[final, 3:]).max() < 1e-6


def test_the_committed_panda_figures_come_from_todays_run(table_run):
    """The README shows docs/figures/panda-table/: its committed metrics are
    this run's, to 1e-6 relative (the run is deterministic; the slack is for another BLAS
    summing in another order). Regenerate with ``adaptive-interaction run panda-table --out
    docs/figures/panda-table`` (then delete its log.npz)."""
    scenario, _, m = table_run
    if scenario.name != "panda-table":
        pytest.skip("the README's figures are the Panda's")
    committed = json.loads((ROOT / "docs" / "figures" / "panda-table" / "metrics.json").read_text())
    for key in (
        "final_normal_force",
        "final_normal_estimate",
        "time_to_contact",
        "task_peak_force",
    ):
        assert committed[key] == pytest.approx(m[key], rel=1e-6, abs=1e-12), key
