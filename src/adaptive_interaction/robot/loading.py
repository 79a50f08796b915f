"""Loading a robot: the bundled paper arm, example-robot-data arms by name, or any URDF.

A :class:`Robot` bundles a Pinocchio model (with joint friction and rotor inertia), the tip
frame where the contact wrench acts, and the wrench components a controller estimates by
default. Rotor inertia is not a URDF field: it is read from an SRDF next to the URDF
(``<rotor_params>``, Pinocchio's :func:`pinocchio.loadRotorParameters`), which sets
``model.armature``. Viscous and Coulomb friction come from the URDF's
``<dynamics damping=... friction=...>`` (``model.damping``, ``model.friction``).
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
import warnings
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import FloatArray, check_type, vector
from ..errors import (
    InvalidArgument,
    MeshesMissing,
    ModelError,
    NonPhysicalInertia,
    SrdfJointsSkipped,
)
from .locking import (
    lock_joints,
    lock_request,
    mimic_joints,
    off_chain_joints,
    with_mimic_joints_locked,
)
from .model import WRENCH_COMPONENTS, Robot, frame_id
from .registry import resolve
from .tip import add_tool_point, default_tip


@contextlib.contextmanager
def _native_stderr_captured() -> Iterator[list[str]]:
    """Capture what native code (urdfdom) writes to the process's stderr.

    The URDF parser prints its diagnostics on file descriptor 2 before Pinocchio raises;
    they are collected here (and put in the error message) instead of being spilled
    beside the library's one-line error.
    """
    messages: list[str] = []
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError, AttributeError):  # no real fd 2 (e.g. some notebooks)
        yield messages
        return
    with tempfile.TemporaryFile(mode="w+b") as sink:
        os.dup2(sink.fileno(), 2)
        try:
            yield messages
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            messages.extend(sink.read().decode(errors="replace").splitlines())


def load_robot(
    name_or_path: str | Path,
    tip_frame: str | None = None,
    *,
    wrench: tuple[str, ...] | None = None,
    srdf: str | Path | None = None,
    locked_joints: Sequence[str] | Mapping[str, float | None] = (),
    lock_off_chain: bool = False,
    tip_offset: ArrayLike | None = None,
    load_visuals: bool = False,
) -> Robot:
    """Load a robot by name or URDF path.

    Args:
        name_or_path: A bundled name (``"paper_2dof"``), an example-robot-data name
            (``"panda"``, ``"ur5"``, ``"ur10"``, ``"kinova"``, ``"xarm7"``, ``"z1"``, ...), or
            the path of a ``.urdf`` file.
        tip_frame: Contact frame; default the robot's tool frame (for a URDF path: the
            tool frame at the chain's one moving end, :func:`~.tip.default_tip`).
        wrench: Default wrench components to estimate (e.g. ``("fx", "fy", "fz")``); for a
            URDF path, default the forces along the world axes its joints move the tip in
            (:func:`moving_force_axes`: ``("fx", "fz")`` for an arm in the xz plane).
        srdf: SRDF with ``<rotor_params>`` (armature) and reference postures; for a URDF
            path, default ``<same stem>.srdf`` beside it if that exists.
        locked_joints: Joints to fix: names (at their reference-posture value, e.g.
            fingers) or ``{name: value}`` ([rad] or [m]; ``None``: the reference value).
        lock_off_chain: Also fix every joint that does not move the tip frame (one arm of
            Baxter or PR2 with the rest of the robot still; fingers past the tip).
        tip_offset: A tool point ``(x, y, z)`` [m] in the tip frame's axes: the contact
            frame becomes a new frame ``<tip_frame>_tool_point`` there.
        load_visuals: Also load the visual geometry (meshes), for the viewer.

    Raises:
        RobotNotFound: ``name_or_path`` is neither a known name nor an existing file.
        FrameNotFound: ``tip_frame`` is not a frame of the model.
        ModelError: The URDF or SRDF cannot be parsed, or the robot has a floating base.
        InvalidArgument: A locked joint that is not in the model or a value out of its
            limits; a tree with several moving ends and no ``tip_frame``.
    """
    check_type("tip_frame", tip_frame, (str, type(None)))
    spec, urdf, package_dirs, srdf_path, name = resolve(name_or_path, srdf)
    # A named robot's own locks (the Panda's fingers) stay; the caller's add to them or
    # override their values.
    locked = {**dict.fromkeys(spec.locked_joints if spec else ()), **lock_request(locked_joints)}
    locked = with_mimic_joints_locked(urdf, locked)
    offset = None if tip_offset is None else vector("tip_offset", tip_offset, 3)
    model, visual = _build(urdf, package_dirs, load_visuals)
    posture = _reference_posture(model, srdf, srdf_path)
    tip = tip_frame if tip_frame is not None else (spec.tip_frame if spec else None)
    if lock_off_chain:
        # The tip chosen on the whole tree: once a gripper's joint is locked, its jaw would
        # look like the chain's end.
        tip = tip if tip is not None else default_tip(model, urdf)
        locked |= off_chain_joints(model, frame_id(model, tip), locked)
    locked_values: dict[str, tuple[float, ...]] = {}
    if locked:
        model, visual, posture, locked_values = lock_joints(
            model, visual, posture, locked, mimic_joints(urdf)
        )
    if model.nv == 0 and lock_off_chain:
        raise InvalidArgument(
            "tip_frame", "a frame some joint moves", f"{tip!r}, fixed to the base of {urdf.name}"
        )
    if model.nv == 0:
        raise InvalidArgument(
            "locked_joints",
            "joints that leave the arm at least one moving joint",
            f"all of {urdf.name}'s joints locked: {sorted(locked_values)}",
        )
    if tip is None:
        tip = default_tip(model, urdf)
    if offset is not None:
        tip = add_tool_point(model, tip, offset)
    if isinstance(wrench, str):
        raise InvalidArgument(
            "wrench", "a tuple of component names, e.g. ('fx', 'fz')", repr(wrench)
        )
    wrench_names = tuple(wrench) if wrench is not None else (spec.wrench if spec else None)
    if wrench_names is None:
        wrench_names = moving_force_axes(model, frame_id(model, tip), posture)
    for component in wrench_names:
        if component not in WRENCH_COMPONENTS:
            raise InvalidArgument("wrench", f"component names from {WRENCH_COMPONENTS}", component)
    return Robot(
        name=name,
        model=model,
        tip_frame=tip,
        tip_frame_id=frame_id(model, tip),
        wrench=wrench_names,
        urdf_path=urdf,
        visual_model=visual,
        reference_posture=np.asarray(posture, dtype=float),
        locked_joints=locked_values,
    )


def _build(
    urdf: Path, package_dirs: list[str], load_visuals: bool
) -> tuple[pin.Model, pin.GeometryModel | None]:
    """The URDF's model (and visual geometry); refuses a floating base."""
    try:
        with _native_stderr_captured() as native_messages:
            model = pin.buildModelFromUrdf(str(urdf))
    except (RuntimeError, ValueError) as error:
        detail = next((line.strip() for line in native_messages if line.strip()), "")
        detail = f" ({detail})" if detail else ""
        raise ModelError(f"urdf: cannot build a model from {urdf}: {error}{detail}") from error
    visual = _visuals(model, urdf, package_dirs) if load_visuals else None
    if model.nv == 0:
        raise ModelError(f"urdf: {urdf} has no moving joint")
    _check_masses(urdf)
    _check_limits(model, urdf)
    _warn_non_physical_inertias(model, urdf)
    floating = [
        model.names[j]
        for j in range(1, model.njoints)
        if model.joints[j].shortname() in ("JointModelFreeFlyer", "JointModelPlanar")
    ]
    if floating:
        raise ModelError(
            f"urdf: {urdf} has a floating base (joint {floating[0]!r}); the controller "
            "actuates every joint, so give the arm a fixed base (a fixed joint to the world)"
        )
    return model, visual


def _visuals(model: pin.Model, urdf: Path, package_dirs: list[str]) -> pin.GeometryModel:
    """The URDF's visual geometry; :class:`MeshesMissing` names the first mesh that cannot
    be loaded (the message of the mesh loader, whose first line is its source file)."""
    try:
        with _native_stderr_captured():
            return pin.buildGeomFromUrdf(
                model, str(urdf), pin.GeometryType.VISUAL, package_dirs=package_dirs
            )
    except (RuntimeError, ValueError) as error:
        lines = [line.strip() for line in str(error).splitlines() if line.strip()]
        what = next((line for line in lines if "resource" in line or "Mesh" in line), lines[-1])
        what = what.removeprefix("message:").strip()
        raise MeshesMissing(f"urdf: the meshes of {urdf.name} cannot be loaded: {what}") from error


def _check_masses(urdf: Path) -> None:
    """Refuse a link whose ``<inertial><mass value>`` is negative or not a finite number
    (Pinocchio builds such a model; its dynamics are then meaningless), naming the link."""
    try:
        links = ElementTree.parse(urdf).getroot().iter("link")
    except (ElementTree.ParseError, OSError):  # Pinocchio parsed it: nothing to add
        return
    for link in links:
        mass = link.find("inertial/mass")
        if mass is None:
            continue
        text = mass.get("value", "")
        try:
            value = float(text)
        except ValueError:
            value = float("nan")
        if not (np.isfinite(value) and value >= 0.0):
            raise ModelError(
                f"urdf: link {link.get('name')!r} of {urdf.name} has mass {text!r} kg: "
                "expected a finite mass >= 0 (a negative mass has no physical meaning)"
            )


def _check_limits(model: pin.Model, urdf: Path) -> None:
    """Refuse a joint whose lower position limit is above its upper one, naming it (a
    swapped ``lower``/``upper``; a URDF's ``0..0`` is no limit, and fine)."""
    for j in range(1, model.njoints):
        joint = model.joints[j]
        for i in range(joint.idx_q, joint.idx_q + joint.nq):
            lower, upper = model.lowerPositionLimit[i], model.upperPositionLimit[i]
            if lower > upper:
                raise ModelError(
                    f"urdf: joint {model.names[j]!r} of {urdf.name} has limits lower={lower:g}"
                    f" > upper={upper:g}: expected lower <= upper (swapped?)"
                )


#: Slack of the checks on principal moments, relative to the largest moment or to the
#: body's mass times (1 mm)², whichever is larger (a URDF's rounding: a point mass lumped
#: with fixed links comes out at ±1e-20 kg m²).
INERTIA_TOLERANCE = 1e-9


def _warn_non_physical_inertias(model: pin.Model, urdf: Path) -> None:
    """Warn (:class:`NonPhysicalInertia`) once per joint whose body (the links it moves
    rigidly, lumped by Pinocchio) has an inertia no rigid body has."""
    for j in range(1, model.njoints):
        inertia = model.inertias[j]
        if inertia.mass <= 0.0:
            continue
        moments = np.linalg.eigvalsh(inertia.inertia)  # ascending
        slack = INERTIA_TOLERANCE * max(float(moments[-1]), inertia.mass * 1e-6)
        if moments[0] < -slack or moments[0] + moments[1] < moments[2] - slack:
            links = [f.name for f in model.frames if f.parentJoint == j and f.type == pin.BODY]
            warnings.warn(
                f"urdf: link {links[0] if links else model.names[j]!r} of {urdf.name} has an "
                f"inertia no rigid body has (principal moments {np.round(moments, 9).tolist()} "
                "kg m²: expected >= 0 with I1 + I2 >= I3); identification with physical "
                "parameters will refuse it",
                NonPhysicalInertia,
                stacklevel=4,
            )


def _reference_posture(
    model: pin.Model, srdf: str | Path | None, srdf_path: Path | None
) -> FloatArray:
    """The SRDF's reference posture (its rotor parameters written into ``model``), else
    the neutral configuration."""
    posture = pin.neutral(model)
    if srdf is not None and (srdf_path is None or not srdf_path.is_file()):
        raise ModelError(f"srdf: no such file {srdf}")
    if srdf_path is not None and srdf_path.is_file():
        text = srdf_path.read_text(errors="replace")
        if "rotor_params" in text:
            _check_rotor_joints(model, text, srdf_path)
        try:
            if "rotor_params" in text:
                pin.loadRotorParameters(model, str(srdf_path), False)
            if "group_state" in text:
                pin.loadReferenceConfigurations(model, str(srdf_path), False)
        except (RuntimeError, ValueError) as error:
            raise ModelError(f"srdf: cannot read {srdf_path}: {error}") from error
        for key in ("neutral", "default", "home", "qpos", "ready"):
            if key in model.referenceConfigurations:
                posture = np.array(model.referenceConfigurations[key])
                break
    return np.asarray(posture, dtype=float)


def _check_rotor_joints(model: pin.Model, text: str, path: Path) -> None:
    """Warn (:class:`SrdfJointsSkipped`) if the SRDF's ``<rotor_params>`` name joints the
    model does not have: Pinocchio skips them, so a typo left a joint's armature at 0
    without a word. (A warning: a larger robot's SRDF names joints its arm's URDF lacks.)"""
    try:
        root = ElementTree.fromstring(text)
    except ElementTree.ParseError:
        return  # (XML Pinocchio's parser may still read, e.g. an undeclared xacro: prefix)
    names = [
        joint.get("name") for params in root.iter("rotor_params") for joint in params.iter("joint")
    ]
    unknown = [name for name in names if name not in model.names]
    if unknown:
        warnings.warn(
            f"srdf: <rotor_params> of {path.name} name joints {unknown} that {model.name} "
            f"does not have (its joints: {list(model.names)[1:]}): their rotor inertia is "
            "skipped",
            SrdfJointsSkipped,
            stacklevel=4,
        )


def moving_force_axes(model: pin.Model, tip_frame_id: int, posture: ArrayLike) -> tuple[str, ...]:
    """The default estimated wrench of a URDF: the forces along the world axes its joints
    move the tip in (``("fx", "fz")`` for an arm in the xz plane, all three otherwise).

    An axis is kept where its row of the tip's translation Jacobian is nonzero at the
    posture or at any of four configurations about it (0.3 rad or m away, a fixed seed),
    so that a singular posture does not hide it. A force along an axis the tip cannot move
    in is never observable (eq. 18): with all three axes, ``check_observability`` would
    refuse a planar arm's own default controller.
    """
    data = model.createData()
    rng = np.random.default_rng(0)
    q0 = np.asarray(posture, dtype=float)
    configurations = [q0] + [
        pin.integrate(model, q0, 0.3 * rng.uniform(-1.0, 1.0, model.nv)) for _ in range(4)
    ]
    motion = np.zeros(3)
    for q in configurations:
        J = pin.computeFrameJacobian(model, data, q, tip_frame_id, pin.LOCAL_WORLD_ALIGNED)
        J = np.reshape(J, (6, model.nv))  # one joint: Pinocchio returns a vector
        motion = np.maximum(motion, np.max(np.abs(J[:3]), axis=1))
    moving = motion > 1e-9 * max(float(np.max(motion)), 1e-300)
    return tuple(name for name, keep in zip(("fx", "fy", "fz"), moving, strict=True) if keep)
