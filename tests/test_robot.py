"""Robot loading: bundled arm, example-robot-data arms, URDF paths, errors."""

from __future__ import annotations

import shutil
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

import adaptive_interaction as ai

from .conftest import ROBOT_NAMES


def test_bundled_arm_is_found_in_the_installed_package():
    robots_dir = Path(str(resources.files("adaptive_interaction") / "robots"))
    assert (robots_dir / "paper_2dof.urdf").is_file()
    robot = ai.load_robot("paper_2dof")
    assert robot.urdf_path is not None and robot.urdf_path.parent == robots_dir


def test_paper_arm_has_table_2_values(paper_robot):
    model = paper_robot.model
    assert (paper_robot.nq, paper_robot.nv, paper_robot.tip_frame) == (2, 2, "tip")
    np.testing.assert_allclose(model.armature, [0.267, 0.267])  # I_r1 (and I_r2 = I_r1)
    np.testing.assert_allclose(model.damping, [0.5, 0.5])
    link1, link2 = model.inertias[1], model.inertias[2]
    assert link1.mass == pytest.approx(9.78 + 14.0)  # link 1 + motor 2 at the elbow
    assert link2.mass == pytest.approx(4.45)
    # Centre of mass of link 1 with motor 2: (M1 Lc1 + Mm2 L1) / (M1 + Mm2).
    assert link1.lever[0] == pytest.approx((9.78 * 0.136 + 14.0 * 0.359) / 23.78)
    # Tip at L1 + L2 along x at q = 0; q1 = +90° lifts it to +z (vertical plane, gravity -z).
    ik = ai.reference.InverseKinematics(paper_robot)
    np.testing.assert_allclose(ik.tip_position(np.zeros(2)), [0.599, 0, 0], atol=1e-12)
    np.testing.assert_allclose(ik.tip_position(np.array([np.pi / 2, 0])), [0, 0, 0.599], atol=1e-12)


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_named_robots_load(robots, name):
    robot = robots[name]
    assert robot.nv >= 2
    assert robot.tip_frame in robot.frame_names
    assert robot.reference_posture.shape == (robot.nq,)
    assert not any("finger" in joint or "Gripper" in joint for joint in robot.joint_names)


def test_urdf_path_and_tip_frame(tmp_path):
    source = Path(str(resources.files("adaptive_interaction") / "robots" / "paper_2dof.urdf"))
    urdf = tmp_path / "my_arm.urdf"
    shutil.copy(source, urdf)
    robot = ai.load_robot(urdf, tip_frame="link2")
    assert robot.name == "my_arm" and robot.tip_frame == "link2"
    # No SRDF beside the copy: no rotor inertia.
    np.testing.assert_array_equal(robot.model.armature, 0.0)


def test_unknown_robot_lists_known_names():
    with pytest.raises(ai.RobotNotFound) as info:
        ai.load_robot("not-a-robot")
    assert "panda" in info.value.known and "paper_2dof" in str(info.value)
    assert isinstance(info.value, LookupError)


def test_unknown_frame_lists_frames():
    with pytest.raises(ai.FrameNotFound, match="^tip_frame: no frame named 'hand'") as info:
        ai.load_robot("paper_2dof", tip_frame="hand")
    assert "tip" in info.value.available


def test_malformed_urdf(tmp_path):
    urdf = tmp_path / "broken.urdf"
    urdf.write_text("<robot name='x'><link name='a'><joint>")
    with pytest.raises(ai.ModelError, match="^urdf: "):
        ai.load_robot(urdf)


def test_payload_changes_only_the_copy(paper_robot):
    heavy = paper_robot.with_payload(0.5, center=(0.03, 0, 0))
    assert heavy.model.inertias[2].mass == pytest.approx(4.95)
    assert paper_robot.model.inertias[2].mass == pytest.approx(4.45)
    with pytest.raises(ai.InvalidArgument, match="^mass: "):
        paper_robot.with_payload(-1.0)


def test_locked_joints_and_their_values_are_reported(robots):
    """The Panda's fingers are locked at the SRDF's default posture; finger 2, which the
    SRDF leaves out, mimics finger 1 (multiplier 1) and follows it (it stayed at neutral, 0,
    against the URDF's coupling); the paper arm locks nothing."""
    panda = robots["panda"]
    assert panda.locked_joints == {
        "panda_finger_joint1": (0.001,),
        "panda_finger_joint2": (0.001,),
    }
    assert panda.nv == 7 and not set(panda.locked_joints) & set(panda.joint_names)
    assert robots["paper_2dof"].locked_joints == {}


def test_a_floating_base_is_refused(tmp_path):
    """A free-flyer base would be 'actuated' by the controller (83 N on the base z): the
    loader refuses it, naming the joint and what to do."""
    urdf = tmp_path / "floating.urdf"
    urdf.write_text(
        """<robot name="floating">
  <link name="world"/>
  <link name="base"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0"
    ixz="0" iyz="0"/></inertial></link>
  <link name="arm"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0"
    ixz="0" iyz="0"/></inertial></link>
  <joint name="base_free" type="floating"><parent link="world"/><child link="base"/></joint>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"""
    )
    with pytest.raises(ai.ModelError, match="floating base \\(joint 'base_free'\\)"):
        ai.load_robot(urdf)


def test_mimic_joints_are_locked_with_a_warning():
    """The Panda by path: its second finger mimics the first; it is locked (with a warning
    naming it) instead of becoming an independent actuated joint."""
    urdf = ai.robot.example_robot_data_root() / "example-robot-data/robots"
    path = urdf / "panda_description/urdf/panda.urdf"
    with pytest.warns(ai.errors.MimicJointsLocked, match="panda_finger_joint2"):
        panda = ai.load_robot(path, tip_frame="panda_hand_tcp")
    assert "panda_finger_joint2" in panda.locked_joints
    assert "panda_finger_joint2" not in panda.joint_names and panda.nv == 8


def test_the_default_tip_is_the_tool_frame_and_trees_need_one_named():
    """By path, with no tip named: the Kinova's tool frame (it was a finger tip, the last
    frame of the model), the UR10's tool0; a legged robot is refused, listing its ends."""
    root = ai.robot.example_robot_data_root() / "example-robot-data/robots"
    kinova = ai.load_robot(root / "kinova_description/robots/kinova.urdf")
    assert kinova.tip_frame == "j2s6s200_end_effector"
    assert ai.load_robot(root / "ur_description/urdf/ur10_robot.urdf").tip_frame == "tool0"
    with pytest.raises(ai.InvalidArgument, match="tree with 4 moving ends.*FL_FOOT"):
        ai.load_robot(root / "solo_description/robots/solo12.urdf")


def test_a_grippers_two_fingers_are_one_end_whose_tool_is_the_hand():
    """The Panda by path, as ``run --robot`` loads it: the tip is chosen on the whole tree,
    where both fingers are still moving ends; they are one gripper on one arm, so the tip
    is the hand's tool frame and the fingers are locked off the chain (7 joints, as the
    registered Panda)."""
    root = ai.robot.example_robot_data_root() / "example-robot-data/robots"
    with pytest.warns(ai.errors.MimicJointsLocked):
        panda = ai.load_robot(root / "panda_description/urdf/panda.urdf", lock_off_chain=True)
    assert panda.tip_frame == "panda_hand_tcp" and panda.nv == 7
    assert {"panda_finger_joint1", "panda_finger_joint2"} <= set(panda.locked_joints)


def test_a_robot_s_repr_is_one_line_that_names_it():
    """Printed in a notebook or a log, a robot is its name, tip and wrench on one line, not
    Pinocchio's multi-line model dump."""
    robot = ai.load_robot("paper_2dof")
    text = repr(robot)
    assert "\n" not in text and "name='paper_2dof'" in text and "tip_frame='tip'" in text
