"""Locked joints: grippers, mimic joints and the rest of a robot around the arm, fixed at a
configuration value (Pinocchio's ``buildReducedModel``)."""

from __future__ import annotations

import warnings
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pinocchio as pin

from .._validation import FloatArray
from ..errors import InvalidArgument, MimicJointsLocked


def _mimic_joints(urdf: Path) -> tuple[str, ...]:
    """The URDF's joints with a ``<mimic>`` element (coupled to another joint)."""
    try:
        root = ElementTree.parse(urdf).getroot()
    except (ElementTree.ParseError, OSError):
        return ()  # Pinocchio's parser reports it
    return tuple(
        joint.get("name", "") for joint in root.iter("joint") if joint.find("mimic") is not None
    )


def with_mimic_joints_locked(urdf: Path, locked: tuple[str, ...]) -> tuple[str, ...]:
    """``locked`` plus the mimic joints, with a warning for those the caller did not name.

    Pinocchio would model a mimic joint as an independent actuated one (the Panda by path:
    nv 9, its fingers driven apart); the controller has no use for a coupled joint, so it is
    fixed at its reference value.
    """
    extra = tuple(name for name in _mimic_joints(urdf) if name not in locked)
    if extra:
        warnings.warn(
            MimicJointsLocked(
                f"urdf: mimic joints {list(extra)} of {urdf.name} are locked at their "
                "reference value (pass them in locked_joints to say so)"
            ),
            stacklevel=3,
        )
    return locked + extra


def lock_joints(
    model: pin.Model,
    visual: pin.GeometryModel | None,
    posture: FloatArray,
    locked: tuple[str, ...],
) -> tuple[pin.Model, pin.GeometryModel | None, FloatArray, dict[str, tuple[float, ...]]]:
    """The model with ``locked`` joints fixed at ``posture``; the reduced posture and the
    locked joints' values."""
    missing = [name for name in locked if not model.existJointName(name)]
    if missing:
        raise InvalidArgument("locked_joints", f"joints of the model {list(model.names)}", missing)
    ids = [model.getJointId(name) for name in locked]
    keep = np.ones(model.nq, dtype=bool)
    values: dict[str, tuple[float, ...]] = {}
    for name, joint_id in zip(locked, ids, strict=True):
        joint = model.joints[joint_id]
        keep[joint.idx_q : joint.idx_q + joint.nq] = False
        values[name] = tuple(float(v) for v in posture[joint.idx_q : joint.idx_q + joint.nq])
    if visual is None:
        reduced = pin.buildReducedModel(model, ids, posture)
        return reduced, None, posture[keep], values
    reduced, reduced_visual = pin.buildReducedModel(model, visual, ids, posture)
    return reduced, reduced_visual, posture[keep], values
