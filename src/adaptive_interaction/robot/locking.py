"""Locked joints: grippers, mimic joints and the rest of a robot around the arm, fixed at a
configuration value (Pinocchio's ``buildReducedModel``).

A lock request maps a joint name to the value it is fixed at, or to ``None`` for the
reference posture's value. Values are joint coordinates in the joint's own unit ([rad] for
revolute joints, [m] for prismatic ones; a continuous joint takes its angle [rad]).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pinocchio as pin

from .._validation import FloatArray
from ..errors import InvalidArgument, MimicJointsLocked

#: Joint name → value it is locked at (``None``: the reference posture's value).
LockRequest = dict[str, float | None]


def lock_request(locked_joints: object) -> LockRequest:
    """``locked_joints`` as a :data:`LockRequest`: a sequence of names (locked at the
    reference posture) or a mapping ``{name: value}`` (``None`` for the reference value).

    Raises:
        InvalidArgument: Not names, or a value that is not a finite real number.
    """
    if isinstance(locked_joints, str):
        raise InvalidArgument(
            "locked_joints", "a sequence of joint names or a {name: value} mapping", "a string"
        )
    if isinstance(locked_joints, Mapping):
        request: LockRequest = {}
        for name, given in locked_joints.items():
            value = _lock_value(given)
            if value is not None and (
                isinstance(value, bool)
                or not isinstance(value, (int, float, np.floating, np.integer))
                or not math.isfinite(value)
            ):
                raise InvalidArgument(
                    "locked_joints", f"a finite joint value for {name!r} [rad or m]", repr(value)
                )
            request[_joint_name(name)] = None if value is None else float(value)
        return request
    try:
        return {_joint_name(name): None for name in locked_joints}  # type: ignore[attr-defined]
    except TypeError:
        raise InvalidArgument(
            "locked_joints",
            "a sequence of joint names or a {name: value} mapping",
            type(locked_joints).__name__,
        ) from None


def _lock_value(value: object) -> object:
    """A value as :attr:`Robot.locked_joints` reports it (a 1-tuple, or a continuous joint's
    ``(cos, sin)``) as the number :func:`lock_request` takes, so a robot's locks load it
    again; anything else unchanged (checked by the caller)."""
    if isinstance(value, (tuple, list)) and len(value) == 1:
        return value[0]
    if isinstance(value, (tuple, list)) and len(value) == 2:
        return math.atan2(float(value[1]), float(value[0]))
    return value


def _joint_name(name: object) -> str:
    if not isinstance(name, str):
        raise InvalidArgument("locked_joints", "joint names (strings)", repr(name))
    return name


#: A mimic joint's relation: ``q = multiplier · q_parent + offset``.
Mimic = tuple[str, float, float]


def mimic_joints(urdf: Path) -> dict[str, Mimic]:
    """The URDF's moving joints with a ``<mimic>`` element (coupled to another joint), each
    with its relation ``(parent joint, multiplier, offset)``.

    A fixed joint with a ``<mimic>`` (the TALOS gripper's) is no joint of the model.
    """
    try:
        root = ElementTree.parse(urdf).getroot()
    except (ElementTree.ParseError, OSError):
        return {}  # Pinocchio's parser reports it
    mimics = {}
    for joint in root.iter("joint"):
        mimic = joint.find("mimic")
        if mimic is not None and joint.get("type") != "fixed":
            relation = (
                mimic.get("joint", ""),
                float(mimic.get("multiplier", 1.0)),
                float(mimic.get("offset", 0.0)),
            )
            mimics[joint.get("name", "")] = relation
    return mimics


def with_mimic_joints_locked(urdf: Path, locked: LockRequest) -> LockRequest:
    """``locked`` plus the mimic joints, with a warning for those the caller did not name.

    Pinocchio would model a mimic joint as an independent actuated one (the Panda by path:
    nv 9, its fingers driven apart); the controller has no use for a coupled joint, so it is
    fixed where its relation puts it (:func:`lock_joints`).
    """
    extra = [name for name in mimic_joints(urdf) if name not in locked]
    if extra:
        warnings.warn(
            MimicJointsLocked(
                f"urdf: mimic joints {extra} of {urdf.name} are locked at their "
                "reference value (pass them in locked_joints to say so)"
            ),
            stacklevel=3,
        )
    return {**locked, **dict.fromkeys(extra)}


def off_chain_joints(model: pin.Model, tip_frame_id: int, locked: LockRequest) -> LockRequest:
    """The joints that do not move the tip frame (the other arm, the head, the fingers past
    the tip), not already in ``locked``, each locked at its reference value."""
    chain = set(model.supports[model.frames[tip_frame_id].parentJoint])
    return {
        model.names[j]: None
        for j in range(1, model.njoints)
        if j not in chain and model.names[j] not in locked
    }


def lock_joints(
    model: pin.Model,
    visual: pin.GeometryModel | None,
    posture: FloatArray,
    locked: LockRequest,
    mimics: dict[str, Mimic] | None = None,
) -> tuple[pin.Model, pin.GeometryModel | None, FloatArray, dict[str, tuple[float, ...]]]:
    """The model with the ``locked`` joints fixed; the reduced posture and the locked
    joints' configuration values. A mimic joint locked without a value follows its
    relation (``mimics``) from its parent's value (the Panda's second finger at the first's).

    Raises:
        InvalidArgument: A name that is no joint of the model, or a value outside the
            joint's limits.
    """
    missing = [n for n in locked if n == "universe" or not model.existJointName(n)]
    if missing:
        raise InvalidArgument(
            "locked_joints", f"joints of the model {list(model.names)[1:]}", missing
        )
    posture = np.array(posture, dtype=float)
    ids = [model.getJointId(name) for name in locked]
    keep = np.ones(model.nq, dtype=bool)
    values: dict[str, tuple[float, ...]] = {}
    for (name, value), joint_id in zip(locked.items(), ids, strict=True):
        if value is not None:
            joint = model.joints[joint_id]
            posture[joint.idx_q : joint.idx_q + joint.nq] = _coordinates(
                model, joint_id, name, value
            )
    for name, (parent, multiplier, offset) in (mimics or {}).items():
        if name not in locked or locked[name] is not None or not model.existJointName(parent):
            continue  # not locked, locked at a given value, or its parent is not a joint
        joint, source = model.joints[model.getJointId(name)], model.joints[model.getJointId(parent)]
        if joint.nq == 1 and source.nq == 1:
            posture[joint.idx_q] = multiplier * posture[source.idx_q] + offset
    for name, joint_id in zip(locked, ids, strict=True):
        joint = model.joints[joint_id]
        rows = slice(joint.idx_q, joint.idx_q + joint.nq)
        keep[rows] = False
        values[name] = tuple(float(v) for v in posture[rows])
    _rename_clashing_joints(model, ids)
    if visual is None:
        reduced = pin.buildReducedModel(model, ids, posture)
        return reduced, None, posture[keep], values
    reduced, reduced_visual = pin.buildReducedModel(model, visual, ids, posture)
    return reduced, reduced_visual, posture[keep], values


def _rename_clashing_joints(model: pin.Model, ids: list[int]) -> None:
    """Rename (in place) each joint to lock that shares its name with a link (the SO-100's
    joint and link ``gripper``): Pinocchio turns a locked joint into a frame of its name,
    and two frames of one name make ``buildReducedModel`` fail. The joint's frame becomes
    ``<name>_locked_joint``; the link keeps its name."""
    for joint_id in ids:
        name = model.names[joint_id]
        if any(f.name == name and f.type != pin.FrameType.JOINT for f in model.frames):
            for frame in model.frames:  # the bindings return the frames by reference
                if frame.name == name and frame.type == pin.FrameType.JOINT:
                    frame.name = f"{name}_locked_joint"
            model.names[joint_id] = f"{name}_locked_joint"


def _coordinates(model: pin.Model, joint_id: int, name: str, value: float) -> FloatArray:
    """Configuration coordinates of a one-DOF joint at ``value`` (a continuous joint's angle
    becomes ``(cos, sin)``)."""
    joint = model.joints[joint_id]
    if joint.nv != 1:
        raise InvalidArgument("locked_joints", f"no value for the multi-DOF joint {name!r}", value)
    if joint.nq == 2:
        return np.array([math.cos(value), math.sin(value)])
    lower = float(model.lowerPositionLimit[joint.idx_q])
    upper = float(model.upperPositionLimit[joint.idx_q])
    if lower < upper and not (lower <= value <= upper):
        raise InvalidArgument(
            "locked_joints", f"{name} within its limits [{lower:.4g}, {upper:.4g}]", value
        )
    return np.array([value])
