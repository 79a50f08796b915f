"""The arms a user may bring: every single-chain manipulator example-robot-data ships,
Baxter's and PR2's right arms with the rest of the robot locked, and the bundled arm.

Each entry: the URDF (a path under example-robot-data's ``robots`` folder, or a bundled
name), the tool frame a user would name with ``--tip-frame`` (``None``: the default tip is
already the tool), and a tool point ``--tip-offset`` where the link has no frame at its
end (the double pendulums' links end on their joint axes).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import adaptive_interaction as ai
from adaptive_interaction.robot import example_robot_data_root

ROBOTS = example_robot_data_root() / "example-robot-data" / "robots"

#: name: (URDF under ROBOTS or a bundled name, tip frame, tip offset [m]).
ARMS: dict[str, tuple[str, str | None, tuple[float, float, float] | None]] = {
    "paper_2dof": ("paper_2dof", None, None),
    "asr-twodofs": ("asr_twodof_description/urdf/TwoDofs.urdf", None, None),
    "double-pendulum": (
        "double_pendulum_description/urdf/double_pendulum.urdf",
        None,
        (0.0, 0.0, 0.2),
    ),
    "double-pendulum-continuous": (
        "double_pendulum_description/urdf/double_pendulum_continuous.urdf",
        None,
        (0.0, 0.0, 0.2),
    ),
    "double-pendulum-simple": (
        "double_pendulum_description/urdf/double_pendulum_simple.urdf",
        None,
        None,
    ),
    "finger-edu": ("finger_edu_description/robots/finger_edu.urdf", None, None),
    "so100": ("so_arm_description/urdf/so100.urdf", "gripper", None),
    "so101": ("so_arm_description/urdf/so101.urdf", "gripper_frame_link", None),
    "talos-left-arm": ("talos_data/robots/talos_left_arm.urdf", "gripper_left_base_link", None),
    "ur3": ("ur_description/urdf/ur3_robot.urdf", "tool0", None),
    "ur3-gripper": ("ur_description/urdf/ur3_gripper.urdf", "tool0", None),
    "ur5": ("ur_description/urdf/ur5_robot.urdf", "tool0", None),
    "ur5-joint-limited": ("ur_description/urdf/ur5_joint_limited_robot.urdf", "tool0", None),
    "ur10": ("ur_description/urdf/ur10_robot.urdf", "tool0", None),
    "kinova": ("kinova_description/robots/kinova.urdf", "j2s6s200_end_effector", None),
    "z1": ("z1_description/urdf/z1.urdf", "gripperStator", None),
    "panda": ("panda_description/urdf/panda.urdf", "panda_hand_tcp", None),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", "link_eef", None),
    "baxter-right-arm": ("baxter_description/urdf/baxter.urdf", "right_gripper", None),
    "pr2-right-arm": ("pr2_description/urdf/pr2.urdf", "r_gripper_tool_frame", None),
}


def source(name: str) -> str:
    """What a user passes as ``--robot``: a bundled name or the URDF's path."""
    urdf = ARMS[name][0]
    return urdf if urdf.endswith("2dof") else str(Path(ROBOTS) / urdf)


def load(name: str) -> ai.Robot:
    """The arm as ``run --robot`` loads it (the joints off the tip's chain locked)."""
    _, tip, offset = ARMS[name]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ai.errors.MimicJointsLocked)
        return ai.load_robot(source(name), tip, lock_off_chain=True, tip_offset=offset)


def cli_options(name: str) -> list[str]:
    """``run --robot`` arguments for the arm."""
    _, tip, offset = ARMS[name]
    options = ["--robot", source(name)]
    if tip is not None:
        options += ["--tip-frame", tip]
    if offset is not None:
        options += ["--tip-offset", *(str(v) for v in offset)]
    return options


def one_joint_arm(folder: Path) -> ai.Robot:
    """A one-joint arm (a 1 kg link turning about z, tool 0.2 m out), written into
    ``folder``: what the library refuses (it needs 2 degrees of freedom)."""
    urdf = folder / "one.urdf"
    urdf.write_text(
        '<robot name="one"><link name="base"/><link name="l1"><inertial><mass value="1"/>'
        '<origin xyz="0.1 0 0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" '
        'iyz="0"/></inertial></link><joint name="j1" type="revolute"><parent link="base"/>'
        '<child link="l1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" '
        'velocity="5"/></joint></robot>'
    )
    return ai.load_robot(urdf, tip_offset=(0.2, 0.0, 0.0))
