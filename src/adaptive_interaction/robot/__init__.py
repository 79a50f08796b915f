"""Robots: the bundled paper arm, example-robot-data arms by name, or any URDF.

A :class:`Robot` (:mod:`.model`) bundles a Pinocchio model (with joint friction and rotor
inertia), the tip frame where the contact wrench acts, and the wrench components a
controller estimates by default. :func:`load_robot` (:mod:`.loading`) builds one from a
name (:mod:`.registry`) or a URDF path, picks the default tip (:mod:`.tip`) and fixes the
locked joints (:mod:`.locking`).
"""

from .loading import load_robot
from .model import WRENCH_COMPONENTS, Robot, frame_id
from .registry import ROBOTS, RobotSpec, example_robot_data_root, robot_names
from .tip import TOOL_FRAME_NAMES

__all__ = [
    "ROBOTS",
    "TOOL_FRAME_NAMES",
    "WRENCH_COMPONENTS",
    "Robot",
    "RobotSpec",
    "example_robot_data_root",
    "frame_id",
    "load_robot",
    "robot_names",
]
