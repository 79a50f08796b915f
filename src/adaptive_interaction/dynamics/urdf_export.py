"""Export identified parameters ``π`` (eq. 2) into a URDF (and its SRDF): :func:`write_urdf`.

The URDF text of the robot's source is edited (``xml.etree``), so every kinematic and
visual element stays as it was; what changes:

* **Inertias.** Pinocchio holds one inertia per moving joint, expressed in the joint frame
  (the frame of the joint's child link), and it has merged into it every link hanging from
  that child by fixed joints (and by the joints locked at load time). The whole body is
  written into the joint's child link, ``<inertial>`` with ``<origin xyz="c" rpy="0 0 0">``
  (the centre of mass ``c`` [m] in link axes), the mass [kg] and the rotational inertia
  about the centre of mass in link axes [kg m²] (``Ī_c = Ī_O − m (cᵀc 1 − c cᵀ)``); the
  ``<inertial>`` of each merged link is removed (its share is already in the body).
* **Locked joints** (``robot.locked_joints``, e.g. the Panda's fingers) become ``fixed``
  joints at their locked value, so ``load_robot(path)`` gives the same degrees of freedom
  without being told what to lock.
* **Friction.** ``<dynamics damping="F_v" friction="F_c">`` on each moving joint
  ([N m s/rad], [N m]).
* **Rotor inertia.** URDF has no field for it: an SRDF beside the URDF (same stem) holds
  ``<rotor_params><joint name mass="I_a" gear_ratio="1"/>``, as the bundled arm does
  (``robots/paper_2dof.srdf``); the robot's own SRDF (reference postures) is copied into it.

Floats are written with ``repr`` (17 significant digits), so reading the files back
gives the parameters to rounding (``1e-15`` relative).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import FloatArray, vector
from ..errors import InvalidArgument, ModelError
from ..robot import Robot
from ..robot.registry import ROBOTS, resolve
from .physical import NonPhysicalParameters, physical_violations, with_unit_bodies, zero_bodies
from .regressor import Regressor

__all__ = ["write_urdf"]


def write_urdf(
    robot: Robot,
    parameters: ArrayLike,
    path: str | Path,
    *,
    regressor: Regressor | None = None,
) -> Path:
    """Write ``robot``'s URDF with the parameters ``π`` (and an SRDF with its armature).

    ``load_robot(path)`` then gives a model whose ``π`` (read with the same regressor
    options) equals ``parameters`` to rounding, on any arm: fixed-joint chains and locked
    joints merged by Pinocchio are handled (see the module docstring).

    Args:
        robot: The robot the parameters belong to (its ``urdf_path`` is the source text).
        parameters: The full ``π`` of ``regressor``, shape (n_full_params,): ten inertial
            parameters per body, then the friction / armature blocks the regressor has
            (absent blocks are written as zero).
        path: The URDF to write (``.urdf``); the SRDF goes to ``path.with_suffix(".srdf")``.
        regressor: The layout of ``parameters`` (full, not base); default ``Regressor(robot)``.

    Returns:
        The path written.

    Raises:
        InvalidArgument: ``robot`` was not loaded from a URDF, ``parameters`` has the wrong
            size or is not finite, or ``regressor`` is in base coordinates.
        NonPhysicalParameters: A body's pseudo-inertia is not positive definite or a
            friction / armature entry is negative (the message names the body). A body
            whose ten parameters are all zero is a massless link: it is written without
            an ``<inertial>``, as such a link loads.
    """
    if not isinstance(robot, Robot):
        raise InvalidArgument("robot", "an adaptive_interaction.Robot", type(robot).__name__)
    if robot.urdf_path is None:
        raise InvalidArgument("robot", "a robot loaded from a URDF", "a model built in code")
    regressor = Regressor(robot) if regressor is None else regressor
    if not isinstance(regressor, Regressor) or regressor.base is not None:
        raise InvalidArgument("regressor", "a Regressor on the full π (base=False)", regressor)
    if regressor.model.njoints != robot.model.njoints:
        raise InvalidArgument("regressor", f"a regressor of {robot.name}", regressor.robot.name)
    pi = vector("parameters", parameters, regressor.n_params)
    massless = set(zero_bodies(pi, robot.model.njoints - 1))
    violations = physical_violations(regressor, with_unit_bodies(pi, massless))
    if violations:
        raise NonPhysicalParameters("parameters", violations)
    model = robot.model.copy()
    regressor.apply_parameters(pi, model)
    path = Path(path)
    urdf = _parse(robot.urdf_path)
    joints = {j.get("name"): j for j in urdf.findall("joint")}
    _fix_locked_joints(robot, joints)
    moving = {str(model.names[j]): j for j in range(1, model.njoints)}
    children = _children(urdf)
    links = {link.get("name"): link for link in urdf.findall("link")}
    for name, j in moving.items():
        if name not in joints:
            raise ModelError(f"urdf: joint {name!r} of the model is not in {robot.urdf_path}")
        if model.joints[j].nv != 1:
            raise ModelError(f"urdf: joint {name!r} has {model.joints[j].nv} DOF (1 expected)")
        element = joints[name]
        child = _child(element)
        for merged in _merged_links(child, children, moving):
            for inertial in links[merged].findall("inertial"):
                links[merged].remove(inertial)
        if j - 1 in massless:  # no <inertial>: what a massless link's URDF says
            for inertial in links[child].findall("inertial"):
                links[child].remove(inertial)
        else:
            _write_inertial(links[child], model.inertias[j])
        v = int(model.joints[j].idx_v)
        _write_dynamics(element, float(model.damping[v]), float(model.friction[v]))
    path.parent.mkdir(parents=True, exist_ok=True)
    _write(urdf, path)
    _write_srdf(robot, model, moving, path.with_suffix(".srdf"))
    return path


def _parse(path: Path) -> ET.Element:
    """The root element of an XML file (URDF or SRDF)."""
    try:
        return ET.parse(path).getroot()
    except (ET.ParseError, OSError) as error:
        raise ModelError(f"cannot read {path}: {error}") from error


def _write(root: ET.Element, path: Path) -> None:
    tree = ET.ElementTree(root)
    ET.indent(tree)
    tree.write(path, encoding="unicode", xml_declaration=True)


def _f(value: float) -> str:
    return repr(float(value))


def _child(joint: ET.Element) -> str:
    child = joint.find("child")
    if child is None or child.get("link") is None:
        raise ModelError(f"urdf: joint {joint.get('name')!r} has no child link")
    return str(child.get("link"))


def _children(urdf: ET.Element) -> dict[str, list[ET.Element]]:
    """The joints leaving each link (by parent link name)."""
    out: dict[str, list[ET.Element]] = {}
    for joint in urdf.findall("joint"):
        parent = joint.find("parent")
        if parent is not None:
            out.setdefault(str(parent.get("link")), []).append(joint)
    return out


def _merged_links(
    link: str, children: dict[str, list[ET.Element]], moving: dict[str, int]
) -> list[str]:
    """The links Pinocchio merged into ``link``'s body: reached by non-moving joints."""
    merged: list[str] = []
    stack = [link]
    while stack:
        current = stack.pop()
        for joint in children.get(current, []):
            if joint.get("name") not in moving:
                child = _child(joint)
                merged.append(child)
                stack.append(child)
    return merged


def _origin(element: ET.Element) -> tuple[FloatArray, FloatArray]:
    origin = element.find("origin")
    xyz = origin.get("xyz", "0 0 0") if origin is not None else "0 0 0"
    rpy = origin.get("rpy", "0 0 0") if origin is not None else "0 0 0"
    return np.array(xyz.split(), dtype=float), np.array(rpy.split(), dtype=float)


def _set_origin(element: ET.Element, xyz: FloatArray, rpy: FloatArray) -> None:
    origin = element.find("origin")
    if origin is None:
        origin = ET.SubElement(element, "origin")
    origin.set("xyz", " ".join(_f(v) for v in xyz))
    origin.set("rpy", " ".join(_f(v) for v in rpy))


def _fix_locked_joints(robot: Robot, joints: dict[str | None, ET.Element]) -> None:
    """Turn each locked joint into a ``fixed`` joint at its locked value."""
    for name, values in robot.locked_joints.items():
        element = joints.get(name)
        if element is None:
            raise ModelError(f"urdf: locked joint {name!r} is not in {robot.urdf_path}")
        kind = element.get("type")
        xyz, rpy = _origin(element)
        axis_element = element.find("axis")
        axis = np.array(
            (axis_element.get("xyz", "1 0 0") if axis_element is not None else "1 0 0").split(),
            dtype=float,
        )
        axis = axis / np.linalg.norm(axis)
        rotation = pin.rpy.rpyToMatrix(rpy)
        if kind == "prismatic":
            xyz = xyz + rotation @ axis * values[0]
        elif kind in ("revolute", "continuous"):
            angle = values[0] if len(values) == 1 else math.atan2(values[1], values[0])
            rotation = rotation @ pin.AngleAxis(angle, axis).matrix()
            rpy = pin.rpy.matrixToRpy(rotation)
        elif kind != "fixed":
            raise ModelError(f"urdf: cannot fix locked joint {name!r} of type {kind!r}")
        element.set("type", "fixed")
        for tag in ("axis", "limit", "mimic", "dynamics", "calibration", "safety_controller"):
            for sub in element.findall(tag):
                element.remove(sub)
        _set_origin(element, xyz, rpy)


def _write_inertial(link: ET.Element, inertia: pin.Inertia) -> None:
    """One ``<inertial>``: mass, centre of mass (link axes, no rotation), inertia about it."""
    for old in link.findall("inertial"):
        link.remove(old)
    inertial = ET.Element("inertial")
    link.insert(0, inertial)
    _set_origin(inertial, np.asarray(inertia.lever), np.zeros(3))
    ET.SubElement(inertial, "mass", value=_f(inertia.mass))
    rotational = np.asarray(inertia.inertia)
    ET.SubElement(
        inertial,
        "inertia",
        ixx=_f(rotational[0, 0]),
        ixy=_f(rotational[0, 1]),
        ixz=_f(rotational[0, 2]),
        iyy=_f(rotational[1, 1]),
        iyz=_f(rotational[1, 2]),
        izz=_f(rotational[2, 2]),
    )


def _write_dynamics(joint: ET.Element, damping: float, friction: float) -> None:
    dynamics = joint.find("dynamics")
    if dynamics is None:
        dynamics = ET.SubElement(joint, "dynamics")
    dynamics.set("damping", _f(damping))
    dynamics.set("friction", _f(friction))


def _source_srdf(robot: Robot) -> Path | None:
    """The SRDF the robot was loaded with (registered arm) or the one beside its URDF."""
    assert robot.urdf_path is not None
    for name, spec in ROBOTS.items():
        if spec.srdf is None or robot.urdf_path.name != Path(spec.urdf).name:
            continue
        try:
            _, urdf, _, srdf, _ = resolve(name, None)
        except LookupError:
            continue
        if urdf.resolve() == robot.urdf_path.resolve():
            return srdf
    beside = robot.urdf_path.with_suffix(".srdf")
    return beside if beside.is_file() else None


def _write_srdf(robot: Robot, model: pin.Model, moving: dict[str, int], path: Path) -> None:
    """The source SRDF (postures of the kept joints) with ``<rotor_params>`` = armature."""
    source = _source_srdf(robot)
    if source is not None and source.resolve() != path.resolve():
        root = _parse(source)
    else:
        root = ET.Element("robot", name=str(robot.name))
    for old in root.findall("rotor_params"):
        root.remove(old)
    for state in root.findall("group_state"):
        for joint in state.findall("joint"):
            if joint.get("name") not in moving:
                state.remove(joint)
    rotor = ET.SubElement(root, "rotor_params")
    for name, j in moving.items():
        index = int(model.joints[j].idx_v)
        ET.SubElement(rotor, "joint", name=name, mass=_f(model.armature[index]), gear_ratio="1.0")
    _write(root, path)
