"""MuJoCo's model of a :class:`~adaptive_interaction.robot.Robot`, built from its URDF.

:func:`build_spec` reads the robot's URDF with MuJoCo's own parser (``MjSpec``) and makes it
the same arm as the Pinocchio model:

* ``<visual>``/``<collision>`` are stripped (no mesh folder needed, no robot geometry that
  could collide) and a link named ``world`` is renamed (it clashes with MuJoCo's world);
* the joints locked at load time (:attr:`Robot.locked_joints`, e.g. grippers) are deleted
  and their child bodies welded at the locked value; the URDF's ``mimic`` equalities on
  them go too;
* viscous damping, armature (rotor inertia) and Coulomb friction (MuJoCo ``frictionloss``,
  a dry-friction constraint: real stiction, unlike the built-in plant's smooth law) are
  copied from the Pinocchio model; joint limits are off (the built-in plant has none);
  gravity is the model's;
* a tool sphere and a site sit at the tip frame, on the body of the tip frame's joint.

Pitfalls of MuJoCo 4.0.1 handled here: ``MjsJoint.damping`` is a 3-vector (polynomial
damping, the linear term first); ``compiler.discardvisual`` (on for URDF) silently deletes
geoms with ``contype = conaffinity = 0``, which includes the tool and the surface.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from ...errors import InvalidArgument, PlantMismatch
from ...robot import Robot

#: Names of the added tool geom and tip site.
TOOL_GEOM = "ai_tool"
TIP_SITE = "ai_tip"

#: The plant's integrators, by the library's names (:data:`~..plant.INTEGRATORS`) and by
#: MuJoCo's: ``"rk4"`` is MuJoCo's RK4; ``"implicit-euler"`` is ``implicitfast`` (joint
#: damping implicit: stable with large URDF damping on light wrists, first order).
INTEGRATORS: dict[str, mujoco.mjtIntegrator] = {
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
    "implicit-euler": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
}


def urdf_for_mujoco(urdf_path: str | Path, placeholder_inertias: bool = False) -> str:
    """The URDF as MuJoCo should read it: no visual/collision geometry, no ``world`` link.

    Args:
        urdf_path: Path of the URDF file.
        placeholder_inertias: Replace every rotational inertia by ``1e-6 I`` [kg m²] and
            give a link without ``<inertial>`` a 1e-6 kg placeholder, for a URDF whose
            inertias MuJoCo's compiler refuses (the model's, massless links included, are
            written into the compiled model afterwards, :func:`copy_inertias`).

    Returns:
        The edited URDF text (for :meth:`mujoco.MjSpec.from_string`).
    """
    root = ET.parse(str(urdf_path)).getroot()
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for element in link.findall(tag):
                link.remove(element)
        if link.get("name") == "world":
            link.set("name", "world_link")
        if placeholder_inertias and link.find("inertial") is None:
            _add_placeholder_inertial(link)  # a massless link: MuJoCo needs a mass
        for inertia in link.iter("inertia") if placeholder_inertias else ():
            inertia.attrib.update(ixx="1e-6", iyy="1e-6", izz="1e-6", ixy="0", ixz="0", iyz="0")
    for joint in root.iter("joint"):
        limit = joint.find("limit")
        if limit is not None and limit.get("lower") == limit.get("upper") is not None:
            # An empty range (the double pendulum's 0..0) is no limit; MuJoCo would say so in
            # a MUJOCO_LOG.TXT in the user's working directory.
            limit.attrib.pop("lower")
            limit.attrib.pop("upper")
        for tag in ("parent", "child"):
            end = joint.find(tag)
            if end is not None and end.get("link") == "world":
                end.set("link", "world_link")
    return ET.tostring(root, encoding="unicode")


def _add_placeholder_inertial(link: ET.Element) -> None:
    """A 1e-6 kg placeholder ``<inertial>`` for a link without one (MuJoCo refuses a moving
    body without mass); :func:`copy_inertias` writes the model's zero back after compiling."""
    inertial = ET.SubElement(link, "inertial")
    ET.SubElement(inertial, "mass", value="1e-6")
    ET.SubElement(
        inertial, "inertia", ixx="1e-6", iyy="1e-6", izz="1e-6", ixy="0", ixz="0", iyz="0"
    )


def locked_values(robot: Robot) -> dict[str, float]:
    """``{joint: angle or offset}`` of the robot's locked joints (1-DoF, or continuous
    ``(cos, sin)``, given as its angle) [rad or m]."""
    values = {}
    for name, value in robot.locked_joints.items():
        if len(value) == 1:
            values[name] = float(value[0])
        elif len(value) == 2:
            values[name] = math.atan2(value[1], value[0])
        else:
            raise PlantMismatch(f"locked joint {name}: only 1-DoF joints can be welded")
    return values


def _weld_joint(body: mujoco.MjsBody, joint: mujoco.MjsJoint, value: float) -> None:
    """Move ``body`` by ``joint``'s motion at ``value``, so the joint can be deleted."""
    axis = np.asarray(joint.axis, dtype=float)
    axis /= np.linalg.norm(axis)
    quat = np.asarray(body.quat, dtype=float)
    quat /= np.linalg.norm(quat)
    flat = np.zeros(9)
    mujoco.mju_quat2Mat(flat, quat)
    rotation = flat.reshape(3, 3)
    pos = np.asarray(body.pos, dtype=float)
    if joint.type == mujoco.mjtJoint.mjJNT_SLIDE:
        body.pos = pos + rotation @ (axis * value)
    elif joint.type == mujoco.mjtJoint.mjJNT_HINGE:
        turn = np.zeros(4)
        mujoco.mju_axisAngle2Quat(turn, axis, value)
        turn_matrix = np.zeros(9)
        mujoco.mju_quat2Mat(turn_matrix, turn)
        anchor = np.asarray(joint.pos, dtype=float)  # the rotation is about the anchor
        body.pos = pos + rotation @ (anchor - turn_matrix.reshape(3, 3) @ anchor)
        new_quat = np.zeros(4)
        mujoco.mju_mulQuat(new_quat, quat, turn)
        body.quat = new_quat
    else:
        raise PlantMismatch(f"locked joint {joint.name}: only hinge and slide joints")


def body_of_joint(spec: mujoco.MjSpec, name: str) -> mujoco.MjsBody:
    """The spec's body that carries joint ``name``."""
    for body in spec.bodies:
        if any(joint.name == name for joint in body.joints):
            return body
    raise PlantMismatch(f"MuJoCo's model of the URDF has no joint {name!r}")


def _lock_joints(spec: mujoco.MjSpec, locked: Mapping[str, float]) -> None:
    """Weld the bodies of the locked joints at their value; drop the equalities on them."""
    for equality in list(spec.equalities):
        if equality.name1 in locked or equality.name2 in locked:
            spec.delete(equality)
    for name, value in locked.items():
        body = body_of_joint(spec, name)
        joint = next(j for j in body.joints if j.name == name)
        _weld_joint(body, joint, value)
        spec.delete(joint)


def _copy_joint_dynamics(spec: mujoco.MjSpec, model: pin.Model) -> None:
    """Damping, armature and Coulomb friction from the Pinocchio model; no limits."""
    names = set(model.names[1:])
    for joint in spec.joints:
        if joint.name not in names:
            raise PlantMismatch(f"MuJoCo joint {joint.name!r} is not in the Pinocchio model")
        v = model.joints[model.getJointId(joint.name)].idx_v
        joint.damping = [float(model.damping[v]), 0.0, 0.0]  # MuJoCo 4: polynomial
        joint.armature = float(model.armature[v])
        joint.frictionloss = float(model.friction[v])
        joint.limited = mujoco.mjtLimited.mjLIMITED_FALSE
    missing = names - {joint.name for joint in spec.joints}
    if missing:
        raise PlantMismatch(f"joints {sorted(missing)} of the Pinocchio model are not in MuJoCo")


def _add_tool(spec: mujoco.MjSpec, robot: Robot, tool_radius: float) -> None:
    """A sphere of ``tool_radius`` [m] and a site at the tip frame, on its joint's body."""
    model = robot.model
    frame = model.frames[robot.tip_frame_id]
    body = body_of_joint(spec, model.names[frame.parentJoint])
    quat = pin.Quaternion(frame.placement.rotation)
    wxyz = [quat.w, quat.x, quat.y, quat.z]
    position = np.array(frame.placement.translation, dtype=float)
    body.add_site(name=TIP_SITE, pos=position, quat=wxyz)
    body.add_geom(
        name=TOOL_GEOM,
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=[tool_radius, 0.0, 0.0],
        pos=position,
        quat=wxyz,
        mass=0.0,  # the URDF's inertials are explicit: the geom adds no mass
        contype=0,
        conaffinity=0,
    )


def build_spec(
    robot: Robot,
    *,
    timestep: float,
    integrator: str,
    tool_radius: float,
    urdf_path: str | Path | None = None,
    placeholder_inertias: bool = False,
) -> mujoco.MjSpec:
    """MuJoCo's spec of ``robot``: its URDF with the locked joints welded, the joint
    dynamics of the Pinocchio model and the tool at the tip (no surface yet).

    Args:
        robot: The robot (its URDF, locked joints, joint dynamics and tip frame).
        timestep: MuJoCo's step [s].
        integrator: A key of :data:`INTEGRATORS`.
        tool_radius: Radius of the tool sphere [m].
        urdf_path: The URDF to read; default ``robot.urdf_path``.
        placeholder_inertias: See :func:`urdf_for_mujoco`.

    Raises:
        InvalidArgument: No URDF, or an unknown integrator.
        PlantMismatch: The joints of the URDF and of the model do not correspond.
    """
    urdf = robot.urdf_path if urdf_path is None else urdf_path
    if urdf is None:
        raise InvalidArgument("robot", "a robot loaded from a URDF (MuJoCo reads it)", robot.name)
    if integrator not in INTEGRATORS:
        raise InvalidArgument("integrator", f"one of {tuple(INTEGRATORS)}", repr(integrator))
    spec = mujoco.MjSpec.from_string(urdf_for_mujoco(urdf, placeholder_inertias))
    spec.compiler.discardvisual = False  # else the tool and surface geoms are deleted
    spec.option.timestep = timestep
    spec.option.integrator = INTEGRATORS[integrator]
    spec.option.gravity = np.array(robot.model.gravity.linear, dtype=float)
    _lock_joints(spec, locked_values(robot))
    _copy_joint_dynamics(spec, robot.model)
    _add_tool(spec, robot, tool_radius)
    return spec


def set_body_inertia(m: mujoco.MjModel, body: int, inertia: pin.Inertia) -> None:
    """Write a Pinocchio spatial inertia (body frame: mass, centre of mass, rotational
    inertia about it) into a compiled model's ``body`` (mass, ``ipos``, principal inertia
    and its axes). Call ``mj_setConst`` after."""
    principal, axes = np.linalg.eigh(np.array(inertia.inertia, dtype=float))
    if np.linalg.det(axes) < 0:
        axes[:, 0] = -axes[:, 0]
    quat = pin.Quaternion(axes)
    m.body_mass[body] = inertia.mass
    m.body_ipos[body] = np.array(inertia.lever, dtype=float)
    m.body_inertia[body] = np.maximum(principal, 0.0)
    m.body_iquat[body] = [quat.w, quat.x, quat.y, quat.z]


def copy_inertias(m: mujoco.MjModel, model: pin.Model) -> None:
    """Give each MuJoCo body that carries a joint the inertia Pinocchio gives that joint
    (which includes its fixed children: MuJoCo's ``fusestatic`` merged them into the body
    too), e.g. for a true robot with a payload, whose inertias are not in the URDF. The
    build-time check verifies the result."""
    for j in range(1, model.njoints):
        body = int(m.jnt_bodyid[m.joint(model.names[j]).id])
        set_body_inertia(m, body, model.inertias[j])
