"""The default tip frame of a model: the tool frame at the chain's one moving end."""

from __future__ import annotations

from pathlib import Path

import pinocchio as pin

from ..errors import InvalidArgument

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
