"""A stick figure for arms whose URDF has no visual geometry (the viewer draws it instead).

Each moving joint gets a sphere at its origin, and a capsule from its origin to each
child joint's origin and to the tip frame when the tip hangs off it. The segment from joint
``j`` to a child is fixed in ``j``'s frame (the child's ``jointPlacement`` translation), so
Pinocchio's visualiser moves the capsules with the joints like any visual mesh.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .._validation import FloatArray
from ..robot import Robot

#: Colours (RGBA) of the links and the joints.
LINK_COLOR = np.array([0.55, 0.6, 0.7, 1.0])
JOINT_COLOR = np.array([0.9, 0.55, 0.2, 1.0])

#: Capsule radius as a fraction of the longest segment, and its floor [m].
RADIUS_FRACTION, MIN_RADIUS = 0.04, 0.002


def skeleton_geometry(robot: Robot) -> pin.GeometryModel:
    """The stick figure of ``robot`` as a visual :class:`pinocchio.GeometryModel`."""
    import coal  # Pinocchio's collision library, installed with it

    model = robot.model
    segments = _segments(model, robot.tip_frame_id)
    longest = max((float(np.linalg.norm(offset)) for _, offset in segments), default=0.0)
    radius = max(RADIUS_FRACTION * longest, MIN_RADIUS)
    geometry = pin.GeometryModel()
    for joint in range(1, model.njoints):
        sphere = pin.GeometryObject(
            f"skeleton_joint_{joint}", joint, pin.SE3.Identity(), coal.Sphere(1.5 * radius)
        )
        sphere.meshColor = JOINT_COLOR
        geometry.addGeometryObject(sphere)
    for index, (joint, offset) in enumerate(segments):
        length = float(np.linalg.norm(offset))
        if length < 1e-9:
            continue  # coincident origins: the joint's sphere draws them
        shape = coal.Capsule(radius, length)  # (radius, full length of the axis)
        capsule = pin.GeometryObject(
            f"skeleton_link_{index}", joint, _segment_placement(offset), shape
        )
        capsule.meshColor = LINK_COLOR
        geometry.addGeometryObject(capsule)
    return geometry


def _segments(model: pin.Model, tip_frame: int) -> list[tuple[int, FloatArray]]:
    """``(joint, offset)`` pairs: a segment from joint ``joint``'s origin to ``offset`` [m]
    in its frame (each child joint's origin, and the tip's; joint 0, the world, holds the
    post to the first joint)."""
    segments = [
        (int(model.parents[child]), np.array(model.jointPlacements[child].translation))
        for child in range(1, model.njoints)
    ]
    tip = model.frames[tip_frame]
    segments.append((int(tip.parentJoint), np.array(tip.placement.translation)))
    return segments


def _segment_placement(offset: FloatArray) -> pin.SE3:
    """The placement of a capsule (along its z axis, centred) spanning 0 → ``offset``."""
    z = offset / np.linalg.norm(offset)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    rotation = np.column_stack((x, np.cross(z, x), z))
    return pin.SE3(rotation, 0.5 * offset)
