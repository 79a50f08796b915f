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


def default_tip(model: pin.Model, urdf: Path) -> str:
    """The tool frame at the chain's one moving end.

    Among the frames at the last joint that no other frame hangs from (the ends of its
    fixed links: a tool flange, finger pads), the first whose name looks like a tool frame
    (:data:`TOOL_FRAME_NAMES`), else the last one.

    Raises:
        InvalidArgument: The model is a tree with several moving ends (legs, several
            arms, actuated fingers): which one touches the surface is the user's choice;
            the message lists them.
    """
    parents = set(model.parents[1:])
    leaves = [j for j in range(1, model.njoints) if j not in parents]
    hung = {frame.parentFrame for frame in model.frames}
    ends = {
        j: [f.name for i, f in enumerate(model.frames) if f.parentJoint == j and i not in hung]
        for j in leaves
    }
    if len(leaves) > 1:
        names = [frames[-1] for frames in ends.values() if frames]
        raise InvalidArgument(
            "tip_frame",
            f"the contact frame named: {urdf.name} is a tree with {len(leaves)} moving "
            f"ends, e.g. {names}",
            "none",
        )
    candidates = ends[leaves[0]] or [model.frames[model.nframes - 1].name]
    for pattern in TOOL_FRAME_NAMES:
        named = [name for name in candidates if pattern in name.lower()]
        if named:
            return named[0]
    return candidates[-1]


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
