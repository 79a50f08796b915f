"""Your own arm, loaded by path and given a contact task sized to it.

Loading: locks with values, the rest of a robot locked around one arm (Baxter, PR2), a tool
point where the link has no frame (the double pendulum), URDFs a plain loader fails on (the
SO-100's joint and link both named ``gripper``; TALOS's ``<mimic>`` on fixed joints).
The task: :func:`ai.scenarios.arm_task` on arms of 2 to 8 joints, planar and spatial, the
orientation held as far as the joints allow.
"""

from __future__ import annotations

import json
import warnings

import numpy as np
import pinocchio as pin
import pytest

import adaptive_interaction as ai
from adaptive_interaction.analysis.metrics import all_metrics
from adaptive_interaction.cli import main
from adaptive_interaction.robot import example_robot_data_root
from adaptive_interaction.scenarios import arm_reach, arm_task
from adaptive_interaction.scenarios.contact_rate import contact_frequency, resolves_contact

from .arms import ARMS, cli_options, load
from .small_arms import CARTESIAN_XZ, LIGHT_3R, PAN_TILT, RP_SHORT_SLIDER, planar_3r

ROBOTS = example_robot_data_root() / "example-robot-data" / "robots"
BAXTER = ROBOTS / "baxter_description/urdf/baxter.urdf"
PR2 = ROBOTS / "pr2_description/urdf/pr2.urdf"
PENDULUM = ROBOTS / "double_pendulum_description/urdf/double_pendulum.urdf"
SO100 = ROBOTS / "so_arm_description/urdf/so100.urdf"
SO101 = ROBOTS / "so_arm_description/urdf/so101.urdf"


def _load(path, tip=None, **options) -> ai.Robot:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ai.errors.MimicJointsLocked)
        return ai.load_robot(path, tip, lock_off_chain=True, **options)


# ---------------------------------------------------------------------- loading
def test_one_arm_of_a_robot_with_the_rest_locked():
    """Baxter's right arm: the 7 joints that move ``right_gripper``, every other joint
    (head, left arm, fingers) locked and reported."""
    baxter = _load(BAXTER, "right_gripper")
    assert baxter.joint_names == tuple(
        f"right_{j}" for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")
    )
    assert "head_pan" in baxter.locked_joints and "left_s0" in baxter.locked_joints
    pr2 = _load(PR2, "r_gripper_tool_frame")
    assert pr2.nv == 8 and pr2.joint_names[0] == "torso_lift_joint"  # a prismatic joint


def test_a_joint_locked_at_a_value():
    ur5 = ai.load_robot("ur5", locked_joints={"wrist_3_joint": 0.3, "wrist_2_joint": None})
    assert ur5.nv == 4 and ur5.locked_joints["wrist_3_joint"] == (0.3,)
    with pytest.raises(ai.InvalidArgument, match="wrist_3_joint within its limits"):
        ai.load_robot("ur5", locked_joints={"wrist_3_joint": 100.0})
    with pytest.raises(ai.InvalidArgument, match="locked_joints"):
        ai.load_robot("ur5", locked_joints="wrist_3_joint")
    with pytest.raises(ai.InvalidArgument, match="locked_joints"):
        ai.load_robot("ur5", locked_joints={"wrist_3_joint": float("nan")})


def test_a_tool_point_is_a_new_frame_at_the_offset():
    """The double pendulum's ``link2`` frame sits on joint 2's axis; 0.2 m along the link
    (its z) the tip moves. Checked against the parent frame's placement to 1e-12 (one SE3
    product)."""
    pendulum = ai.load_robot(PENDULUM, tip_offset=(0.0, 0.0, 0.2))
    assert pendulum.tip_frame == "link2_tool_point"
    model, data = pendulum.model, pendulum.model.createData()
    q = np.array([0.4, -0.7])
    pin.framesForwardKinematics(model, data, q)
    parent = data.oMf[model.getFrameId("link2")]
    expected = parent.act(np.array([0.0, 0.0, 0.2]))
    np.testing.assert_allclose(data.oMf[pendulum.tip_frame_id].translation, expected, atol=1e-12)
    with pytest.raises(ai.InvalidArgument, match="tip_offset"):
        ai.load_robot(PENDULUM, tip_offset=(0.0, 0.2))


def test_urdfs_that_used_to_fail_load():
    """SO-100: locking its ``gripper`` joint, whose name its gripper link shares, made
    Pinocchio's buildReducedModel raise "Several frames match"; TALOS's arm has
    ``<mimic>`` on fixed joints, which were passed as joints to lock."""
    so100 = _load(SO100, "gripper")
    assert so100.nv == 5 and so100.locked_joints == {"gripper": (0.0,)}
    assert so100.tip_frame == "gripper" and "gripper_locked_joint" in so100.frame_names
    talos = ai.load_robot(ROBOTS / "talos_data/robots/talos_left_arm.urdf")
    assert talos.nv == 7


# ---------------------------------------------------------------------- the arm's reach
@pytest.mark.parametrize("name", ["paper_2dof", "ur5"])
def test_the_task_estimates_the_wrench_the_user_chose(name):
    """``load_robot(..., wrench=("fz",))``: the task estimates the normal force alone and
    holds it (5 N to 1e-5 on both; no bare IndexError on the UR5, and no fx estimated on the
    planar arm). A choice without the pressed component is refused."""
    scenario = arm_task(ai.load_robot(name, wrench=("fz",)))
    log = ai.simulate(scenario)
    hold = log.t > log.t[-1] - scenario.task.window
    normal = scenario.task.contact.normal
    for wrench in (log.h, log.h_hat):  # the true force and its estimate
        force = wrench[hold][:, :3] @ normal
        np.testing.assert_allclose(force, scenario.task.desired_force, rtol=1e-5)
    np.testing.assert_array_equal(log.h_hat[:, :2], 0.0)  # fx, fy are not estimated
    with pytest.raises(ai.InvalidArgument, match="components including 'fz'"):
        arm_task(ai.load_robot(name, wrench=("fx",)))


@pytest.mark.parametrize("force, stiffness", [(5.0, 5.0), (5000.0, 5000.0)])
def test_a_press_deeper_than_the_arm_reaches_names_the_surface(force, stiffness):
    """h_d / k = 1 m on a 0.6 m arm: where no start reaches the press, the surface is named
    (not "no start pose ... name another --tip-frame, or --lock fewer joints").
    A deep press that some start does reach still builds (the UR5 at 10 N on 100 N/m, a
    0.3 m press: an up-front bound would refuse it)."""
    with pytest.raises(ai.InvalidArgument, match=r"^stiffness: expected a surface on which"):
        arm_task(ai.load_robot("paper_2dof"), desired_force=force, stiffness=stiffness)
    assert (
        arm_task(_load("ur5"), desired_force=10.0, stiffness=100.0).task.contact.stiffness == 100.0
    )


def test_the_reach_tells_planar_from_spatial():
    paper = arm_reach(ai.load_robot("paper_2dof"))
    assert (paper.position_rank, paper.plane_axis) == (2, 1)  # moves in x–z
    np.testing.assert_allclose(paper.reach, 0.6, rtol=0.02)  # L1 + L2 = 0.6 m (sampled)
    assert arm_reach(_load(SO101, "gripper_frame_link")).position_rank == 3
    with pytest.raises(ai.InvalidArgument, match="tip-offset"):
        arm_task(ai.load_robot(PENDULUM))  # link2 sits on the joint axis


@pytest.mark.slow
def test_a_five_dof_arm_holds_the_tool_axis_and_leaves_its_spin_free():
    """SO-101 (5 joints): the task holds the tool axis down ("axis"), not the orientation a
    5-DOF arm cannot hold. Along the stroke the CLIK reference keeps the axis within 1e-6
    rad of straight down (measured 1e-11) and the position within 1e-5 m, 1 % of the task's
    1 mm penetration (measured 3e-6 m: the lag of its semi-implicit Euler step)."""
    scenario = arm_task(_load(SO101, "gripper_frame_link"))
    assert scenario.task.held_orientation == "axis"
    tracker = ai.simulation.build.build_tracker(scenario)
    tracker.reset(scenario.task.initial_guess)
    worst_axis = worst_position = 0.0
    for k in range(4500):
        t = k * 1e-3
        x, v, a = scenario.task.path.sample(t)
        tracker.track(x, v, a, 1e-3, t)
        placement = tracker.data.oMf[tracker._frame]
        axis = scenario.task.tool_orientation[:, scenario.task.tool_axis]
        cross = np.cross(placement.rotation[:, scenario.task.tool_axis], axis)
        worst_axis = max(worst_axis, float(np.linalg.norm(cross)))
        worst_position = max(worst_position, float(np.linalg.norm(placement.translation - x)))
    assert worst_axis < 1e-6 and worst_position < 1e-5


# ---------------------------------------------------------------------- the task, run
@pytest.mark.slow
@pytest.mark.parametrize("arm", list(ARMS))
def test_run_robot_holds_the_force_on_every_arm(arm, tmp_path):
    """``run --robot URDF --tip-frame TOOL`` on every arm of the catalogue (2 to 8 joints,
    planar and spatial, by path as a user would): the contact task sized to the arm holds
    the force and its estimate within 2 % of h_d over the last second (the target;
    measured below 0.05 % on all of them), inside the joint limits."""
    out = tmp_path / arm
    assert main(["run", *cli_options(arm), "--out", str(out), "--no-progress"]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["final_force_error"] < 0.02, metrics
    assert metrics["final_estimate_error"] < 0.02, metrics
    assert metrics["joint_limit_violation"] == 0.0


# ---------------------------------------------------------------------- the CLI
def test_run_robot_with_options_writes_the_arm_to_metrics(tmp_path, capsys):
    out = tmp_path / "pendulum"
    code = main(
        [
            "run",
            "--robot",
            str(PENDULUM),
            "--tip-offset",
            "0",
            "0",
            "0.2",
            "--force",
            "2",
            "--stiffness",
            "300",
            "--duration",
            "0.2",
            "--out",
            str(out),
            "--no-progress",
        ]
    )
    assert code == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["arm"]["tip_frame"] == "link2_tool_point"
    assert metrics["desired_force"] == 2.0
    assert "link2_tool_point" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv, flag",
    [
        (["run", "paper-adaptive", "--robot", "ur5"], "--robot"),
        (["run", "--force", "3"], "--force"),
        (["run", "--lock", "j=1"], "--lock"),
        (["run", "--robot", "ur5", "--lock", "wrist_3_joint=abc"], "--lock"),
    ],
)
def test_robot_options_are_refused_one_line_exit_2(argv, flag, tmp_path, capsys):
    assert main([*argv, "--out", str(tmp_path), "--no-progress"]) == 2
    error = capsys.readouterr().err.strip()
    assert error.count("\n") == 0 and flag in error


@pytest.mark.slow
def test_fig4_names_each_joint_in_its_unit_and_zooms_on_the_task():
    """PR2's torso joint is prismatic: Fig. 4 labels it [m], not [rad]. A two-phase run
    gets a second panel holding the contact task alone."""
    from adaptive_interaction.analysis.plots import joint_error_figure

    scenario = arm_task(_load(PR2, "r_gripper_tool_frame"), duration=0.05)
    figure = joint_error_figure(ai.simulate(scenario), scenario)
    labels = [line.get_label() for line in figure.axes[0].get_lines()]
    assert labels[0] == "torso_lift_joint [m]" and labels[1].endswith("[rad]")
    assert len(figure.axes) == 1
    free = ai.reference.ExcitingTrajectory.random(
        np.array(ai.scenarios.paper.PAPER_FREE_POSTURE),
        duration=0.1,
        amplitude=0.1,
        base_frequency=1.0,
        harmonics=1,
        seed=1,
    )
    two_phase = ai.scenarios.get("paper-adaptive").replace(free_motion=free, task_duration=0.05)
    figure = joint_error_figure(ai.simulate(two_phase), two_phase)
    assert len(figure.axes) == 2
    # Time from the task's start, as the other figures: the task panel starts at 0, the
    # whole run's panel at minus the free phase.
    assert figure.axes[1].get_lines()[0].get_xdata()[0] == pytest.approx(0.0, abs=1e-9)
    assert figure.axes[0].get_lines()[0].get_xdata()[0] == pytest.approx(
        -two_phase.free_duration, abs=1e-9
    )


@pytest.mark.slow
@pytest.mark.parametrize("arm", list(ARMS))
def test_the_sized_task_holds_on_mujoco(arm):
    """The same tasks on an independent engine (MuJoCo compiling the same URDF; PR2's and
    the finger_edu's inertias, which MuJoCo's parser refuses, written in from the model and
    checked). Without joint friction: force and estimate within 2 % of h_d (measured below
    0.01 %). With the URDF's dry friction (Z1, xArm7, TALOS: MuJoCo's frictionloss), a
    joint at rest holds any torque within ±F_c, which no sensorless estimate can tell from a
    contact force: the estimate stays within the stiction bound h_bound + 1 % of h_d
    at every step of the last second, the joints hold (below 1e-3 rad), and with MuJoCo's
    own friction law in the controller's smooth sign the mean error is at most the target's
    3 % of h_d (measured 0.63 % TALOS, 0.06 % Z1, 1.25 % xArm7; 6.1 % on the xArm7 without
    MuJoCo's friction law in the sign)."""
    robot = load(arm)
    scenario = arm_task(robot).replace(plant="mujoco")
    log = ai.simulate(scenario)
    metrics = all_metrics(log, scenario)
    if not np.any(robot.model.friction > 0.0):
        assert metrics["final_force_error"] < 0.02, metrics
        assert metrics["final_estimate_error"] < 0.02, metrics
        return
    final = log.t >= log.t[-1] - scenario.task.window + 0.5 * scenario.dt
    n, h_d = scenario.task.contact.normal, scenario.task.desired_force
    error = np.abs((log.h_hat[final, :3] - log.h[final, :3]) @ n)
    assert np.all(error <= np.abs(log.h_bound[final, :3]) @ np.abs(n) + 0.01 * h_d)
    assert metrics["final_joint_error"] < 1e-3
    assert error.mean() <= 0.03 * h_d


@pytest.mark.slow
@pytest.mark.parametrize(
    "force, stiffness",
    [(5.0, 100.0), (5.0, 3e4), (5.0, 1e5), (5.0, 1e6), (5.0, 1e7), (0.01, 5000.0), (200.0, 5000.0)],
)
def test_the_task_holds_on_any_surface_and_set_point(force, stiffness):
    """``--force`` and ``--stiffness`` far from the defaults (the UR5): the gap is at most
    three set-point penetrations (the approach speed scales as h_d / k: a 3 mm gap left a
    1e6 N/m surface untouched after 7.5 s), the shift bound at least twice the travel (2 cm
    capped 5 N on 100 N/m at 1.7 N), and K_h from the true stiffness (the table's 1e-3 at
    1e5 N/m built the force at 0.1 /s: 33 % error). Within 2 % (measured below 1e-4). A
    steel-like 1e7 N/m needs a faster loop than 1 kHz can damp: the task is built at the
    lowest rate that builds the force (4 kHz; at 1 kHz it ended 16 % off), in 16 s (the
    search took 8 minutes when it stroke-checked every start)."""
    scenario = arm_task(_load("ur5"), desired_force=force, stiffness=stiffness)
    assert (scenario.physics.control_rate > 1000.0) == (stiffness == 1e7)
    metrics = all_metrics(ai.simulate(scenario), scenario)
    assert metrics["final_force_error"] < 0.02, metrics
    assert metrics["final_estimate_error"] < 0.02, metrics


# ------------------------------------------------------------------------------ refusals
def test_locks_add_to_a_named_robots_own_and_load_back():
    """A lock given for the Panda keeps its fingers locked (added to, not replacing, the
    robot's own locks, which would let the fingers move); a robot's reported locks load
    again (values as 1-tuples)."""
    panda = ai.load_robot("panda", locked_joints={"panda_joint7": 0.5})
    assert panda.nv == 6 and "panda_finger_joint1" in panda.locked_joints
    ur5 = ai.load_robot("ur5", locked_joints={"wrist_3_joint": 0.3})
    assert ai.load_robot("ur5", locked_joints=ur5.locked_joints).locked_joints == {
        "wrist_3_joint": (0.3,)
    }


def test_nothing_left_to_move_is_refused():
    with pytest.raises(ai.InvalidArgument, match="tip_frame: .*'panda_link0', fixed to the base"):
        _load("panda", "panda_link0")
    everything = {name: None for name in ai.load_robot("ur5").joint_names}
    with pytest.raises(ai.InvalidArgument, match="locked_joints: .*leave the arm at least one"):
        ai.load_robot("ur5", locked_joints=everything)


def test_a_joint_moving_no_mass_is_named(tmp_path):
    """A last link with no ``<inertial>`` and no armature: its joint moves no mass, the mass
    matrix is singular (the plant cannot be simulated, the gains cannot be scaled); the error
    names the joint instead of a LinAlgError from the gains."""
    urdf = tmp_path / "arm.urdf"
    joint = (
        '<joint name="{0}" type="revolute"><parent link="{1}"/><child link="{2}"/>'
        '<origin xyz="{3} 0 0"/><axis xyz="0 1 0"/>'
        '<limit lower="-3" upper="3" effort="50" velocity="3"/></joint>'
    )
    inertial = (
        '<inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.01" iyy="0.01" '
        'izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'
    )
    urdf.write_text(
        f'<robot name="arm"><link name="base"/><link name="l1">{inertial}</link><link name="l2"/>'
        + joint.format("j1", "base", "l1", 0.0)
        + joint.format("j2", "l1", "l2", 0.4)
        + "</robot>"
    )
    robot = ai.load_robot(urdf, "l2", tip_offset=(0.3, 0.0, 0.0), wrench=("fx", "fz"))
    with pytest.raises(ai.errors.ModelError, match="joint 'j2' of arm moves no mass"):
        ai.Gains.for_robot(robot)
    assert main(["run", "--robot", str(urdf), "--tip-frame", "l2", "--no-progress"]) == 2
    plant = ai.simulation.PinocchioPlant(robot, None)  # the plant's failure names it too
    with pytest.raises(ai.SimulationDiverged, match=r"\(joint 'j2' of arm moves no mass"):
        plant.step(np.ones(2), 1e-3)


def test_bad_robot_arguments_are_typed():
    with pytest.raises(ai.InvalidArgument, match="robot: expected an adaptive_interaction Robot"):
        arm_task("ur5")
    with pytest.raises(ai.InvalidArgument, match="robot: expected an adaptive_interaction Robot"):
        ai.Gains.for_robot("panda")
    assert (
        main(
            [
                "run",
                "--robot",
                "ur5",
                "--lock",
                "wrist_3_joint=0",
                "--lock",
                "wrist_3_joint=1",
                "--no-progress",
            ]
        )
        == 2
    )


def test_mujoco_runs_a_moving_link_without_an_inertial(tmp_path):
    """MuJoCo's compiler needs a positive mass on every moving body; Pinocchio does not.
    A link without ``<inertial>`` gets a 1e-6 kg placeholder to compile, then the model's
    zero is written back: the compiled mass of l2 is exactly 0 and the plant's build-time
    check (mass matrix and bias forces against Pinocchio's) passes.
    An explicit zero mass is still refused in one line, naming the arm."""
    from adaptive_interaction.simulation.mujoco import MujocoPlant

    inertial = (
        '<inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.01" iyy="0.01" '
        'izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'
    )
    joint = (
        '<joint name="{0}" type="revolute"><parent link="{1}"/><child link="{2}"/>'
        '<origin xyz="{3} 0 0"/><axis xyz="0 1 0"/>'
        '<limit lower="-3" upper="3" effort="50" velocity="3"/></joint>'
    )
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(
        f'<robot name="arm"><link name="base"/><link name="l1">{inertial}</link><link name="l2"/>'
        f'<link name="l3">{inertial}</link>'
        + joint.format("j1", "base", "l1", 0.0)
        + joint.format("j2", "l1", "l2", 0.4)
        + joint.format("j3", "l2", "l3", 0.2)
        + "</robot>"
    )
    robot = ai.load_robot(urdf, "l3", wrench=("fx", "fz"))
    plant = MujocoPlant(robot, None)  # runs the build-time check
    assert plant.model.body_mass[plant.model.body("l2").id] == 0.0
    zero_mass = (
        '<inertial><mass value="0"/>'
        '<inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>'
    )
    urdf.write_text(
        urdf.read_text().replace('<link name="l2"/>', f'<link name="l2">{zero_mass}</link>')
    )
    with pytest.raises(ai.errors.ModelError, match="MuJoCo cannot compile arm.*give it a small"):
        MujocoPlant(ai.load_robot(urdf, "l3", wrench=("fx", "fz")), None)


def test_the_peak_force_of_the_task_is_reported():
    """A bouncing contact (the whole-body ``human.urdf`` peaked at 230 N against 5 N) shows in
    ``task_peak_force``, relative to h_d; on the paper's run the approach overshoots by a
    few percent (measured 1.033) and never falls below the final force."""
    scenario = ai.scenarios.get("paper")
    log = ai.simulate(scenario)
    metrics = all_metrics(log, scenario)
    peak = float(np.max(log.h[:, :3] @ scenario.task.contact.normal)) / scenario.task.desired_force
    assert metrics["task_peak_force"] == pytest.approx(peak, rel=1e-12)
    assert 1.0 <= metrics["task_peak_force"] < 1.2


def test_an_unobservable_wrench_names_the_unseen_component():
    """The paper arm stretched (q = 0) cannot feel a force along its links (x): the refusal
    names fx instead of suggesting "forces only" for a wrench that is only forces."""
    ctrl = ai.AdaptiveInteractionController(ai.Regressor(ai.load_robot("paper_2dof")))
    with pytest.raises(ai.errors.NotObservable, match="mostly along fx\\); drop fx"):
        ctrl.check_observability(np.zeros(2))


def test_clik_tracks_the_plane_of_a_redundant_planar_arm(tmp_path):
    """A planar 3R in the xz plane: the position's y row of ``J`` is zero, so CLIK tracks
    the two in-plane axes; the solve reaches the target to its 1e-10 and the third joint
    holds the posture in the null space."""
    (tmp_path / "planar3r.urdf").write_text(planar_3r())
    robot = ai.load_robot(tmp_path / "planar3r.urdf")
    ik = ai.reference.ClosedLoopIK(robot, held="none", position_axes=(0, 2))
    target = np.array([0.3, 0.0, -0.2])
    q = ik.solve(np.array([0.3, 0.5, 0.5]), target)
    np.testing.assert_allclose(ik.tip_position(q), target, atol=1e-10)
    with pytest.raises(ai.errors.UnreachableTarget, match="singularity"):
        ai.reference.ClosedLoopIK(robot, held="none").track(target, np.zeros(3), np.zeros(3), 1e-3)
    for bad in ((0,), (0, 0), (0, 3), "xz", (True, 2)):
        with pytest.raises(ai.errors.InvalidArgument, match="position_axes"):
            ai.reference.ClosedLoopIK(robot, held="none", position_axes=bad)
    with pytest.raises(ai.errors.InvalidArgument, match="position_axes"):
        ai.reference.ClosedLoopIK(robot, held="axis", position_axes=(0, 2))


@pytest.mark.slow
def test_a_redundant_planar_arm_gets_the_task(tmp_path):
    """``arm_task`` on a planar 3R, where a square position IK does not apply, tracks
    the plane by CLIK. Measured: force and estimate error 9e-7 of h_d, joint
    error 7e-9 rad (at 4 kHz: the light arm on the 5000 N/m table); bounds 3×."""
    (tmp_path / "planar3r.urdf").write_text(planar_3r())
    scenario = arm_task(ai.load_robot(tmp_path / "planar3r.urdf"))
    assert scenario.task.held_orientation == "none" and scenario.task.ik_axes == (0, 2)
    m = all_metrics(ai.simulate(scenario), scenario)
    assert m["final_force_error"] < 3e-6 and m["final_estimate_error"] < 3e-6
    assert m["final_joint_error"] < 2.1e-8
    assert m["joint_limit_violation"] == 0.0


def test_the_contact_frequency_of_a_cartesian_arm_is_its_mass_spring(tmp_path):
    """Two sliders: pressing down moves only the 0.5 kg ram, sideways both bodies (2.5 kg),
    so ω_c = √(k / m) exactly; a 45° normal sees 1 / (½/0.5 + ½/2.5) = 5/6 kg."""
    (tmp_path / "xz.urdf").write_text(CARTESIAN_XZ)
    robot = ai.load_robot(tmp_path / "xz.urdf")
    q, k = np.array([0.1, -0.2]), 1e6
    down, side = np.array([0.0, 0.0, -1.0]), np.array([1.0, 0.0, 0.0])
    assert contact_frequency(robot, q, down, k) == pytest.approx(np.sqrt(k / 0.5), rel=1e-12)
    assert contact_frequency(robot, q, side, k) == pytest.approx(np.sqrt(k / 2.5), rel=1e-12)
    diagonal = (down + side) / np.sqrt(2.0)
    assert contact_frequency(robot, q, diagonal, k) == pytest.approx(np.sqrt(k * 1.2), rel=1e-12)
    # 1414 rad/s down: resolved at 1.5 kHz, not at 1.4 kHz (CONTACT_RESOLUTION = 1).
    assert resolves_contact(robot, q, down, k, 1500.0)
    assert not resolves_contact(robot, q, down, k, 1400.0)


def test_a_surface_no_control_rate_resolves_is_refused(tmp_path):
    """a 1e9 N/m surface under a 0.6 kg arm gave a run that "succeeded" with
    1e5 times the set point. Its contact frequency at every start is above what an 8 kHz
    loop samples, so the task is refused, naming the stiffest surface it would accept."""
    (tmp_path / "light3.urdf").write_text(LIGHT_3R)
    with pytest.raises(ai.errors.InvalidArgument, match=r"stiffness: .* 8 kHz .* got 1e\+09"):
        arm_task(ai.load_robot(tmp_path / "light3.urdf"), stiffness=1e9)


@pytest.mark.slow
def test_a_stiff_surface_under_a_light_arm_holds(tmp_path):
    """The same arm on 1e7 N/m: the search keeps only starts whose contact the rate
    resolves (a start at ω_c dt = 2, 8 kHz, ends the force 37 % off); measured 0.12 %.
    Bound: the 2 % of the other surfaces' test."""
    (tmp_path / "light3.urdf").write_text(LIGHT_3R)
    scenario = arm_task(ai.load_robot(tmp_path / "light3.urdf"), stiffness=1e7)
    assert resolves_contact(
        scenario.robot,
        scenario.task.initial_guess,
        scenario.task.contact.normal,
        1e7,
        scenario.physics.control_rate,
    )
    metrics = all_metrics(ai.simulate(scenario), scenario)
    assert metrics["final_force_error"] < 0.02 and metrics["final_estimate_error"] < 0.02


@pytest.mark.slow
def test_a_short_slider_keeps_most_of_its_travel(tmp_path):
    """An RP arm with 0.2 m of slider travel gets a start pose: the margin off each limit
    is at most a tenth of a joint's range (a 0.05 margin, meant as radians, would leave
    0.1 m for a 0.15 m stroke). Measured: force error 7e-7 of h_d; bound 3×."""
    (tmp_path / "rp.urdf").write_text(RP_SHORT_SLIDER)
    scenario = arm_task(ai.load_robot(tmp_path / "rp.urdf"))
    m = all_metrics(ai.simulate(scenario), scenario)
    assert m["final_force_error"] < 2.1e-6 and m["joint_limit_violation"] == 0.0


def test_a_pan_tilt_is_refused_for_what_it_is(tmp_path):
    """A pan-tilt (its tip on a sphere) is refused with a message saying what was
    expected and what the tip does (not as an arm "moving in the plane with normal ...")."""
    (tmp_path / "pantilt.urdf").write_text(PAN_TILT)
    with pytest.raises(ai.errors.InvalidArgument, match="tip moves in 2 directions only.*pan-tilt"):
        arm_task(ai.load_robot(tmp_path / "pantilt.urdf"))


def test_a_urdfs_default_wrench_is_what_its_tip_can_push(tmp_path):
    """A URDF's default wrench is the forces along the world axes the joints move the
    tip in, so the default controller on a 2-joint arm passes its own check_observability
    (with (fx, fy, fz) it would not)."""
    for name, urdf, expected in (
        ("xz", CARTESIAN_XZ, ("fx", "fz")),
        ("p3", planar_3r(), ("fx", "fz")),
        ("l3", LIGHT_3R, ("fx", "fy", "fz")),
    ):
        (tmp_path / f"{name}.urdf").write_text(urdf)
        robot = ai.load_robot(tmp_path / f"{name}.urdf")
        assert robot.wrench == expected, name
        ctrl = ai.AdaptiveInteractionController(ai.Regressor(robot))
        ctrl.check_observability(robot.reference_posture + 0.3)  # raises NotObservable if not
    assert load("double-pendulum").wrench == ("fy", "fz")  # example-robot-data's, yz plane
    # Given explicitly, it is kept: the check then names the unseen component.
    robot = ai.load_robot(tmp_path / "xz.urdf", wrench=("fx", "fy", "fz"))
    with pytest.raises(ai.errors.NotObservable, match="fy"):
        ai.AdaptiveInteractionController(ai.Regressor(robot)).check_observability(
            robot.reference_posture + 0.3
        )
