"""The :class:`Robot`: a Pinocchio model, its tip frame and its default wrench components."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import FloatArray, positive_scalar, vector
from ..errors import FrameNotFound, InvalidArgument

#: Wrench component names, in the order of Pinocchio's spatial force ``[f; m]``.
WRENCH_COMPONENTS: tuple[str, ...] = ("fx", "fy", "fz", "mx", "my", "mz")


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
    model: pin.Model = field(repr=False)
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

    @property
    def prismatic(self) -> np.ndarray:
        """Which velocity coordinates are a prismatic joint's, shape (nv,) (bool): their
        positions are in [m], their torques in [N]; every other coordinate's in [rad]."""
        out = np.zeros(self.model.nv, dtype=bool)
        for joint in self.model.joints[1:]:
            kind = joint.shortname()
            if kind.startswith("JointModelP") and "Planar" not in kind:
                out[joint.idx_v : joint.idx_v + joint.nv] = True
        return out

    def with_mass_scale(self, scale: float) -> Robot:
        """Return a copy whose every body is ``scale`` times as heavy (its mass and
        rotational inertia, the centre of mass kept: a density error), as the URDF of a
        real arm is off; the copy owns a new model.

        Args:
            scale: The factor, > 0.
        """
        scale = positive_scalar("scale", scale)
        model = self.model.copy()
        for j in range(1, model.njoints):
            inertia = model.inertias[j]
            model.inertias[j] = pin.Inertia(
                scale * inertia.mass, inertia.lever, scale * inertia.inertia
            )
        return dataclasses.replace(self, model=model, name=f"{self.name}*{scale:g}")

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


def limited_coordinates(model: pin.Model) -> np.ndarray:
    """Which configuration coordinates (nq,) have a position limit: those of one-coordinate
    joints with a non-empty, finite range (a continuous joint's cos and sin have none, nor
    has a URDF's empty 0..0 range)."""
    limited = np.zeros(model.nq, dtype=bool)
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if joint.nq == 1:
            lower, upper = (
                model.lowerPositionLimit[joint.idx_q],
                model.upperPositionLimit[joint.idx_q],
            )
            limited[joint.idx_q] = lower < upper < 1e9
    return limited


def frame_id(model: pin.Model, name: str) -> int:
    """Index of frame ``name`` in ``model``; raises :class:`FrameNotFound` listing frames."""
    matches = [i for i, frame in enumerate(model.frames) if frame.name == name]
    if not isinstance(name, str) or not matches:
        raise FrameNotFound(str(name), (frame.name for frame in model.frames))
    # A fixed joint and its child link may share a name (z1's "gripperStator"): the body wins.
    bodies = [i for i in matches if model.frames[i].type == pin.FrameType.BODY]
    return (bodies or matches)[-1]
