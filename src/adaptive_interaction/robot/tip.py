"""The default tip frame of a model: the tool frame at the chain's one moving end."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

from .._validation import FloatArray
from ..errors import InvalidArgument
from .model import frame_id

#: Names a URDF's tool frame usually has, in order of preference (lower case, substrings).
TOOL_FRAME_NAMES = ("tcp", "tool0", "tool", "end_effector", "eef", "ee_link", "tip")
#: Names of a gripper's own joint (lower case, substrings): a last joint so named, on an
#: arm whose other joints are not, moves a jaw, not the tool.
GRIPPER_JOINT_NAMES = ("gripper", "jaw", "finger")
#: Names of a gripper's moving parts (lower case, substrings), never its tool frame.
JAW_NAMES = ("jaw", "finger", "mover")


def default_tip(model: pin.Model, urdf: Path) -> str:
    """The tool frame at the chain's one moving end.

    Among the frames at the last joint that no other frame hangs from (the ends of its
    fixed links: a tool flange, finger pads), the first whose name looks like a tool frame
    (:data:`TOOL_FRAME_NAMES`), else the last one. Where that last joint is a gripper's
    (its name in :data:`GRIPPER_JOINT_NAMES`: Z1's ``jointGripper`` after ``joint6``),
    the tool is the gripper's fixed part: the same choice among the frames at the last
    joint before the gripper's (Z1: ``gripperStator``); name the jaw's frame as the
    tip to press with it. A gripper's jaws on one arm (the Panda's two fingers, before
    one is locked as the other's mimic) are that one end.

    Raises:
        InvalidArgument: The model is a tree with several moving ends (legs, several
            arms, fingers of a hand with joints of their own): which one touches the
            surface is the user's choice; the message lists them.
    """
    parents = set(model.parents[1:])
    leaves = [j for j in range(1, model.njoints) if j not in parents]
    hung = {frame.parentFrame for frame in model.frames}
    ends = {
        j: [f.name for i, f in enumerate(model.frames) if f.parentJoint == j and i not in hung]
        for j in leaves
    }
    jaws = len(leaves) > 1 and all(_is_gripper(model.names[j]) for j in leaves)
    if len(leaves) > 1 and not (jaws and len({_arm_end(model, j) for j in leaves}) == 1):
        names = [frames[-1] for frames in ends.values() if frames]
        raise InvalidArgument(
            "tip_frame",
            f"the contact frame named: {urdf.name} is a tree with {len(leaves)} moving "
            f"ends, e.g. {names}",
            "none",
        )
    leaf = leaves[0]
    candidates = ends[leaf] or [model.frames[model.nframes - 1].name]
    parent = _arm_end(model, leaf)
    if parent != leaf and parent > 0:
        # The ends of the parent's fixed links, the gripper's joint and jaw left out.
        fixed = [
            i
            for i, f in enumerate(model.frames)
            if f.parentJoint == parent and f.type != pin.FrameType.JOINT
        ]
        hung_here = {model.frames[i].parentFrame for i in fixed}
        candidates = [
            model.frames[i].name
            for i in fixed
            if i not in hung_here and not any(p in model.frames[i].name.lower() for p in JAW_NAMES)
        ] or candidates
    for pattern in TOOL_FRAME_NAMES:
        named = [name for name in candidates if pattern in name.lower()]
        if named:
            return named[0]
    return candidates[-1]


def _arm_end(model: pin.Model, joint: int) -> int:
    """The joint a gripper's ``joint`` hangs from, up its own joints (``joint`` itself if it
    moves no jaw)."""
    while joint > 0 and _is_gripper(model.names[joint]):
        joint = int(model.parents[joint])
    return joint


def _is_gripper(joint_name: str) -> bool:
    return any(pattern in joint_name.lower() for pattern in GRIPPER_JOINT_NAMES)


def add_tool_point(model: pin.Model, tip_frame: str, offset: FloatArray) -> str:
    """Add a frame at ``offset`` (3,) [m] from ``tip_frame``, in its axes; return its name.

    A tool point on a link that has no frame there (the double pendulum's link ends at its
    joint axis: the tip of its second link is 0.2 m along it). The new frame hangs from
    ``tip_frame`` with the same orientation; it is named ``<tip_frame>_tool_point``.
    """
    parent_id = frame_id(model, tip_frame)
    parent = model.frames[parent_id]
    name = f"{tip_frame}_tool_point"
    placement = parent.placement * pin.SE3(np.eye(3), np.asarray(offset, dtype=float))
    model.addFrame(
        pin.Frame(name, parent.parentJoint, parent_id, placement, pin.FrameType.OP_FRAME)
    )
    return name
