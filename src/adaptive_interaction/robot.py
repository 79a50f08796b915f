"""Robot loading: the bundled paper arm, example-robot-data arms by name, or any URDF.

A :class:`Robot` bundles a Pinocchio model (with joint friction and rotor inertia), the tip
frame where the contact wrench acts, and the wrench components a controller estimates by
default. Rotor inertia is not a URDF field: it is read from an SRDF next to the URDF
(``<rotor_params>``, Pinocchio's :func:`pinocchio.loadRotorParameters`), which sets
``model.armature``. Viscous and Coulomb friction come from the URDF's
``<dynamics damping=... friction=...>`` (``model.damping``, ``model.friction``).
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import sys
import tempfile
import warnings
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ._validation import FloatArray, positive_scalar, vector
from .errors import FrameNotFound, InvalidArgument, MimicJointsLocked, ModelError, RobotNotFound

#: Wrench component names, in the order of Pinocchio's spatial force ``[f; m]``.
WRENCH_COMPONENTS: tuple[str, ...] = ("fx", "fy", "fz", "mx", "my", "mz")


@dataclass(frozen=True)
class RobotSpec:
    """Where a named robot comes from and how to load it.

    Attributes:
        urdf: Path of the URDF, relative to its data root.
        tip_frame: Default tip (contact) frame.
        srdf: Path of the SRDF (rotor parameters, reference posture), if any.
        locked_joints: Joints fixed at their reference-posture value (grippers).
        wrench: Default estimated wrench components.
        bundled: True for robots shipped inside this package.
    """

    urdf: str
    tip_frame: str
    srdf: str | None = None
    locked_joints: tuple[str, ...] = ()
    wrench: tuple[str, ...] = ("fx", "fy", "fz")
    bundled: bool = False


ROBOTS: dict[str, RobotSpec] = {
    "paper_2dof": RobotSpec(
        "paper_2dof.urdf", "tip", srdf="paper_2dof.srdf", wrench=("fx", "fz"), bundled=True
    ),
    "panda": RobotSpec(
        "panda_description/urdf/panda.urdf",
        "panda_hand_tcp",
        srdf="panda_description/srdf/panda.srdf",
        locked_joints=("panda_finger_joint1", "panda_finger_joint2"),
    ),
    "ur3": RobotSpec("ur_description/urdf/ur3_robot.urdf", "tool0"),
    "ur5": RobotSpec("ur_description/urdf/ur5_robot.urdf", "tool0", "ur_description/srdf/ur5.srdf"),
    "ur10": RobotSpec("ur_description/urdf/ur10_robot.urdf", "tool0"),
    "kinova": RobotSpec(
        "kinova_description/robots/kinova.urdf",
        "j2s6s200_end_effector",
        srdf="kinova_description/srdf/kinova.srdf",
    ),
    "xarm7": RobotSpec(
        "xarm_description/urdf/xarm7.urdf", "link_eef", srdf="xarm_description/srdf/xarm7.srdf"
    ),
    "z1": RobotSpec(
        "z1_description/urdf/z1.urdf",
        "gripperStator",
        srdf="z1_description/srdf/z1.srdf",
        locked_joints=("jointGripper",),
    ),
}


@dataclass(frozen=True, eq=False)
class Robot:
    """A robot arm ready for control.

    Attributes:
        name: Robot name (registry name, or the URDF file stem).
        model: Pinocchio model with ``armature``, ``damping`` (viscous, [N m s/rad]) and
            ``friction`` (Coulomb, [N m]) filled in.
        tip_frame: Name of the frame where the contact wrench acts.
        tip_frame_id: Its Pinocchio frame index.
        wrench: Wrench components estimated by default (names from ``WRENCH_COMPONENTS``).
        urdf_path: The URDF the model came from (``None`` for a model built in code).
        visual_model: Visual geometry (``None`` when not loaded).
        reference_posture: A configuration from the SRDF (or the neutral one), shape (nq,).
        locked_joints: The joints fixed at load time and the configuration values they
            are fixed at (``{name: (q_1, ...)}``, [rad] or [m]); the URDF's model with
            these values is this robot's model.
    """

    name: str
    model: pin.Model
    tip_frame: str
    tip_frame_id: int
    wrench: tuple[str, ...] = ("fx", "fy", "fz")
    urdf_path: Path | None = None
    visual_model: pin.GeometryModel | None = field(default=None, repr=False)
    reference_posture: FloatArray = field(default_factory=lambda: np.zeros(0), repr=False)
    locked_joints: dict[str, tuple[float, ...]] = field(default_factory=dict)

    @property
    def nq(self) -> int:
        """Configuration size."""
        return int(self.model.nq)

    @property
    def nv(self) -> int:
        """Number of degrees of freedom (velocity size)."""
        return int(self.model.nv)

    @property
    def gravity_magnitude(self) -> float:
        """``‖g‖`` of the model [m/s²] (the weight of a mass ``m`` is ``m ‖g‖``)."""
        return float(np.linalg.norm(self.model.gravity.linear))

    @property
    def frame_names(self) -> tuple[str, ...]:
        """Names of all frames of the model."""
        return tuple(frame.name for frame in self.model.frames)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Names of the moving joints, in model order (without ``universe``)."""
        return tuple(self.model.names[1:])

    def with_tip_frame(self, tip_frame: str) -> Robot:
        """Return the same robot with another tip frame."""
        return dataclasses.replace(
            self, tip_frame=tip_frame, tip_frame_id=frame_id(self.model, tip_frame)
        )

    def with_payload(
        self,
        mass: float,
        center: ArrayLike | None = None,
        inertia: ArrayLike | None = None,
    ) -> Robot:
        """Return a copy with a rigid payload attached to the tip frame.

        The payload's inertia is added to the body that carries the tip frame, so every
        dynamic algorithm sees it; the copy owns a new model (this robot is unchanged).

        Args:
            mass: Payload mass [kg], > 0.
            center: Centre of mass in the tip frame [m], shape (3,); default the origin.
            inertia: Rotational inertia about the centre of mass [kg m^2], shape (3, 3);
                default zero (a point mass).
        """
        mass = positive_scalar("mass", mass)
        center_vec = np.zeros(3) if center is None else vector("center", center, 3)
        inertia_mat = np.zeros((3, 3)) if inertia is None else np.asarray(inertia, dtype=float)
        if inertia_mat.shape != (3, 3) or not np.all(np.isfinite(inertia_mat)):
            raise InvalidArgument("inertia", "a finite 3x3 matrix", inertia_mat)
        if not np.allclose(inertia_mat, inertia_mat.T) or np.any(
            np.linalg.eigvalsh(inertia_mat) < 0
        ):
            raise InvalidArgument(
                "inertia", "a symmetric positive semi-definite matrix", inertia_mat
            )
        model = self.model.copy()
        frame = model.frames[self.tip_frame_id]
        payload = pin.Inertia(mass, center_vec, inertia_mat)
        model.inertias[frame.parentJoint] += frame.placement.act(payload)
        return dataclasses.replace(self, model=model, name=f"{self.name}+payload")


def frame_id(model: pin.Model, name: str) -> int:
    """Index of frame ``name`` in ``model``; raises :class:`FrameNotFound` listing frames."""
    matches = [i for i, frame in enumerate(model.frames) if frame.name == name]
    if not isinstance(name, str) or not matches:
        raise FrameNotFound(str(name), (frame.name for frame in model.frames))
    # A fixed joint and its child link may share a name (z1's "gripperStator"): the body wins.
    bodies = [i for i in matches if model.frames[i].type == pin.FrameType.BODY]
    return (bodies or matches)[-1]


def robot_names() -> tuple[str, ...]:
    """Names accepted by :func:`load_robot` (besides URDF paths)."""
    return tuple(ROBOTS)


@cache
def example_robot_data_root() -> Path | None:
    """The ``share`` folder holding example-robot-data's robots, or ``None`` if absent.

    example-robot-data >= 6 installs its files under ``<site-packages>/cmeel.prefix/share``;
    mesh URIs ``package://example-robot-data/...`` resolve against that folder.
    """
    for entry in sys.path:
        share = Path(entry or ".") / "cmeel.prefix" / "share"
        if (share / "example-robot-data" / "robots").is_dir():
            return share
    return None


def _bundled_dir() -> Path:
    return Path(str(resources.files("adaptive_interaction") / "robots"))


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
    locked_joints: tuple[str, ...] = (),
    load_visuals: bool = False,
) -> Robot:
    """Load a robot by name or URDF path.

    Args:
        name_or_path: A bundled name (``"paper_2dof"``), an example-robot-data name
            (``"panda"``, ``"ur5"``, ``"ur10"``, ``"kinova"``, ``"xarm7"``, ``"z1"``, ...), or
            the path of a ``.urdf`` file.
        tip_frame: Contact frame; default the robot's tool frame (for a URDF path: the
            last frame of the model).
        wrench: Default wrench components to estimate (e.g. ``("fx", "fy", "fz")``).
        srdf: SRDF with ``<rotor_params>`` (armature) and reference postures; for a URDF
            path, default ``<same stem>.srdf`` beside it if that exists.
        locked_joints: Joints to fix at their reference-posture value (e.g. fingers).
        load_visuals: Also load the visual geometry (meshes), for the viewer.

    Raises:
        RobotNotFound: ``name_or_path`` is neither a known name nor an existing file.
        FrameNotFound: ``tip_frame`` is not a frame of the model.
        ModelError: The URDF or SRDF cannot be parsed.
    """
    spec, urdf, package_dirs, srdf_path, name = _resolve(name_or_path, srdf)
    locked = tuple(locked_joints) or (spec.locked_joints if spec else ())
    locked = _with_mimic_joints_locked(urdf, locked)
    try:
        with _native_stderr_captured() as native_messages:
            model = pin.buildModelFromUrdf(str(urdf))
        visual = (
            pin.buildGeomFromUrdf(
                model, str(urdf), pin.GeometryType.VISUAL, package_dirs=package_dirs
            )
            if load_visuals
            else None
        )
    except (RuntimeError, ValueError) as error:
        detail = next((line.strip() for line in native_messages if line.strip()), "")
        detail = f" ({detail})" if detail else ""
        raise ModelError(f"urdf: cannot build a model from {urdf}: {error}{detail}") from error
    if model.nv == 0:
        raise ModelError(f"urdf: {urdf} has no moving joint")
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
    posture = pin.neutral(model)
    if srdf is not None and (srdf_path is None or not srdf_path.is_file()):
        raise ModelError(f"srdf: no such file {srdf}")
    if srdf_path is not None and srdf_path.is_file():
        text = srdf_path.read_text(errors="replace")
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
    locked_values: dict[str, tuple[float, ...]] = {}
    if locked:
        model, visual, posture, locked_values = _lock_joints(model, visual, posture, locked)
    tip = tip_frame if tip_frame is not None else (spec.tip_frame if spec else None)
    if tip is None:
        tip = _default_tip(model, urdf)
    wrench_names = tuple(wrench) if wrench is not None else (spec.wrench if spec else None)
    if wrench_names is None:
        wrench_names = ("fx", "fy", "fz")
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


def _resolve(
    name_or_path: str | Path, srdf: str | Path | None
) -> tuple[RobotSpec | None, Path, list[str], Path | None, str]:
    if not isinstance(name_or_path, (str, Path)):
        raise InvalidArgument("name_or_path", "a robot name or a URDF path", repr(name_or_path))
    key = str(name_or_path)
    spec = ROBOTS.get(key)
    if spec is not None:
        if spec.bundled:
            root = _bundled_dir()
        else:
            share = example_robot_data_root()
            if share is None:
                raise RobotNotFound(key, robot_names())
            root = share / "example-robot-data" / "robots"
        urdf = root / spec.urdf
        default_srdf = root / spec.srdf if spec.srdf else None
        package_dirs = [str(root.parent.parent)] if not spec.bundled else [str(root)]
        srdf_path = Path(srdf) if srdf is not None else default_srdf
        return spec, urdf, package_dirs, srdf_path, key
    path = Path(name_or_path)
    if not path.is_file():
        raise RobotNotFound(key, robot_names())
    share = example_robot_data_root()
    package_dirs = [str(path.parent)] + ([str(share)] if share else [])
    srdf_path = Path(srdf) if srdf is not None else path.with_suffix(".srdf")
    return None, path.resolve(), package_dirs, srdf_path, path.stem


#: Names a URDF's tool frame usually has, in order of preference (lower case, substrings).
TOOL_FRAME_NAMES = ("tcp", "tool0", "tool", "end_effector", "eef", "ee_link", "tip")


def _default_tip(model: pin.Model, urdf: Path) -> str:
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


def _mimic_joints(urdf: Path) -> tuple[str, ...]:
    """The URDF's joints with a ``<mimic>`` element (coupled to another joint)."""
    try:
        root = ElementTree.parse(urdf).getroot()
    except (ElementTree.ParseError, OSError):
        return ()  # Pinocchio's parser reports it
    return tuple(
        joint.get("name", "") for joint in root.iter("joint") if joint.find("mimic") is not None
    )


def _with_mimic_joints_locked(urdf: Path, locked: tuple[str, ...]) -> tuple[str, ...]:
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


def _lock_joints(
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
