"""The layout of the parameter vector ``π`` of the regressor (eq. 2): which column is what.

``π`` (``n_params`` entries, each named) holds:

* per moving body, Pinocchio's dynamic parameters of the body about its joint frame:
  ``[m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`` (``Inertia.toDynamicParameters``;
  [kg], [kg m], [kg m²]);
* optionally per degree of freedom, viscous friction ``fv`` [N m s/rad] (column
  ``diag(q̇_r)``), rotor inertia / armature ``Ia`` [kg m²] (column ``diag(q̈_r)``) and
  Coulomb friction ``fc`` [N m] (column ``diag(tanh(q̇_r / v_c))``, a smooth sign of the
  *reference* velocity).

Why the Coulomb column takes ``q̇_r`` and not the measured ``q̇``: compensating with the
measured velocity, ``F̂_c s(q̇)``, is a positive velocity feedback of slope ``F_c / v_c`` near
rest (100 N m s/rad for the xArm7's wrist: 10 N m over 0.01 rad/s) that cancels only a plant
with the identical smooth law; against real dry friction (stiction) it drives a limit cycle.
On ``q̇_r`` the term is feedforward plus a *dissipative* error: the plant's friction
``F_c s(q̇)`` leaves ``σᵀ F_c (s(q̇_r) − s(q̇))`` in ``V̇`` of (10), and since ``s`` is
increasing and ``σ = q̇_r − q̇`` this is ``≥ 0`` and enters ``V̇`` with a minus sign:
``V̇ = −σᵀ (K_D + F) σ − (q̇_r − q̇)ᵀ F_c (s(q̇_r) − s(q̇)) ≤ −σᵀ (K_D + F) σ`` (as the viscous
``F q̇_r`` gives ``−σᵀ F σ``). Against a set-valued dry friction ``f ∈ F_c Sgn(q̇)`` the
mismatch between ``tanh`` and ``Sgn`` is at most ``F_c (1 − tanh(|q̇_r| / v_c))`` per joint, a
bounded disturbance that the same ``V`` bounds (ultimate boundedness).

:class:`ParameterLayout` names the columns, reads ``π`` from a Pinocchio model, writes it
back, and writes the diagonal friction / armature columns of ``Y`` (or ``Yᵀ``).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .._validation import FloatArray, positive_diagonal, positive_scalar
from ..errors import InvalidArgument

#: Names of the ten inertial parameters of one body, in Pinocchio's order.
BODY_PARAMETER_NAMES: tuple[str, ...] = (
    "m",
    "mcx",
    "mcy",
    "mcz",
    "Ixx",
    "Ixy",
    "Iyy",
    "Ixz",
    "Iyz",
    "Izz",
)


def body_names(model: pin.Model) -> tuple[str, ...]:
    """Name of the body moved by each joint (the first BODY frame attached to it)."""
    names = [str(model.names[j]) for j in range(1, model.njoints)]
    for frame in model.frames:
        joint = int(frame.parentJoint)
        if (
            frame.type == pin.FrameType.BODY
            and joint > 0
            and names[joint - 1] == model.names[joint]
        ):
            names[joint - 1] = frame.name
    return tuple(names)


def dof_names(model: pin.Model) -> tuple[str, ...]:
    """Name of each degree of freedom (joint name, with an index for multi-DOF joints)."""
    names: list[str] = []
    for j in range(1, model.njoints):
        nv = model.joints[j].nv
        base = str(model.names[j])
        names.extend([base] if nv == 1 else [f"{base}[{k}]" for k in range(nv)])
    return tuple(names)


class ParameterLayout:
    """The columns of the full parameter vector ``π`` of a model.

    Args:
        model: The robot's Pinocchio model.
        viscous_friction: Add a viscous-friction block (``None``: when ``model.damping``
            has a non-zero entry).
        armature: Add a rotor-inertia block (``None``: when ``model.armature`` does).
        coulomb_friction: Add a smooth Coulomb block (``None``: when ``model.friction``
            does).
        coulomb_velocity: Velocity scale ``v_c`` of the smooth sign [rad/s], > 0: one for
            every joint, or one per degree of freedom (nv,) (a plant whose friction law
            differs per joint, e.g. MuJoCo's soft ``frictionloss``).

    Attributes:
        viscous_friction, armature, coulomb_friction: Which per-DOF blocks are present.
        coulomb_velocity: ``v_c`` [rad/s], a float or (nv,).
        nv: Number of degrees of freedom.
        n_inertial: Number of inertial parameters, ``10 n_bodies``.
        viscous_offset, armature_offset, coulomb_offset: First column of each block in
            ``π`` (``-1`` when absent).
        names: Name of each parameter, e.g. ``"link2.m"``, ``"joint1.fv"``.
        n_params: Number of parameters ``p = len(names)``.
        blocks: ``(enabled, offset)`` of the viscous, armature and Coulomb blocks.
    """

    def __init__(
        self,
        model: pin.Model,
        *,
        viscous_friction: bool | None,
        armature: bool | None,
        coulomb_friction: bool | None,
        coulomb_velocity: float | FloatArray,
    ) -> None:
        for name, flag in (
            ("viscous_friction", viscous_friction),
            ("armature", armature),
            ("coulomb_friction", coulomb_friction),
        ):
            if flag is not None and not isinstance(flag, bool):
                raise InvalidArgument(name, "True, False or None (from the model)", repr(flag))
        self.viscous_friction = bool(
            np.any(model.damping != 0) if viscous_friction is None else viscous_friction
        )
        self.armature = bool(np.any(model.armature != 0) if armature is None else armature)
        self.coulomb_friction = bool(
            np.any(model.friction != 0) if coulomb_friction is None else coulomb_friction
        )
        self.coulomb_velocity: float | FloatArray = (
            positive_scalar("coulomb_velocity", coulomb_velocity)
            if np.ndim(coulomb_velocity) == 0
            else positive_diagonal("coulomb_velocity", coulomb_velocity, model.nv)
        )
        self._inverse_coulomb_velocity = 1.0 / self.coulomb_velocity  # (once: an array's is new)
        nv = self.nv = model.nv
        names = [f"{body}.{p}" for body in body_names(model) for p in BODY_PARAMETER_NAMES]
        self.njoints = model.njoints
        self.n_inertial = 10 * (model.njoints - 1)
        offset = self.n_inertial
        self.viscous_offset = self.armature_offset = self.coulomb_offset = -1
        for enabled, suffix, attr in (
            (self.viscous_friction, "fv", "viscous_offset"),
            (self.armature, "Ia", "armature_offset"),
            (self.coulomb_friction, "fc", "coulomb_offset"),
        ):
            if enabled:
                setattr(self, attr, offset)
                names.extend(f"{dof}.{suffix}" for dof in dof_names(model))
                offset += nv
        self.names: tuple[str, ...] = tuple(names)
        self.n_params: int = offset
        self.blocks: tuple[tuple[bool, int], ...] = (
            (self.viscous_friction, self.viscous_offset),
            (self.armature, self.armature_offset),
            (self.coulomb_friction, self.coulomb_offset),
        )
        self._inertial_only = self.n_params == self.n_inertial
        #: The column views of the last output buffer written (the step's is always one).
        self._views_of: FloatArray | None = None
        self._views_transposed = False
        self._views: tuple[FloatArray, FloatArray | None, FloatArray | None, FloatArray | None]

    def coulomb_sign(self, velocity: FloatArray, out: FloatArray | None = None) -> FloatArray:
        """Smooth sign ``tanh(v / v_c)`` (nv,) of a velocity [rad/s] (the Coulomb columns
        take ``v = q̇_r``, see the module docstring)."""
        out = np.empty(self.nv) if out is None else out
        np.multiply(velocity, self._inverse_coulomb_velocity, out=out)
        return np.tanh(out, out=out)

    # ------------------------------------------------------------------ π ↔ model
    def check_model(self, model: object) -> None:
        """Refuse anything but a ``pinocchio.Model`` with this layout's joints."""
        if not isinstance(model, pin.Model):
            raise InvalidArgument("model", "a pinocchio.Model", type(model).__name__)
        if model.njoints != self.njoints or model.nv != self.nv:
            raise InvalidArgument(
                "model", f"a model with {self.njoints} joints", f"{model.njoints} joints"
            )

    def read(self, model: pin.Model) -> FloatArray:
        """``π`` of a model with this structure (inertias, damping, armature, friction).

        Raises:
            InvalidArgument: ``model`` is not a ``pinocchio.Model`` of this structure.
        """
        self.check_model(model)
        parts = [model.inertias[j].toDynamicParameters() for j in range(1, model.njoints)]
        if self.viscous_friction:
            parts.append(np.asarray(model.damping, dtype=float))
        if self.armature:
            parts.append(np.asarray(model.armature, dtype=float))
        if self.coulomb_friction:
            parts.append(np.asarray(model.friction, dtype=float))
        return np.concatenate(parts)

    def write(self, theta: FloatArray, model: pin.Model) -> None:
        """Write ``π = theta`` (n_params,) into ``model``, in place; absent blocks are zeroed."""
        self.check_model(model)
        for j in range(1, model.njoints):
            block = theta[10 * (j - 1) : 10 * j]
            model.inertias[j] = _inertia(block)
        nv = self.nv
        zeros = np.zeros(nv)
        model.damping = (
            theta[self.viscous_offset : self.viscous_offset + nv].copy()
            if self.viscous_friction
            else zeros
        )
        model.armature = (
            theta[self.armature_offset : self.armature_offset + nv].copy()
            if self.armature
            else zeros
        )
        model.friction = (
            theta[self.coulomb_offset : self.coulomb_offset + nv].copy()
            if self.coulomb_friction
            else zeros
        )

    # ------------------------------------------------------------------ columns of Y
    def write_columns(
        self,
        y_inertial: tuple[FloatArray, FloatArray],
        dq: FloatArray,
        dq_r: FloatArray,
        ddq_r: FloatArray,
        out: FloatArray,
        transposed: bool,
    ) -> None:
        """Write the full ``Y`` (nv, n_params), or ``Yᵀ`` with ``transposed``, into ``out``.

        ``y_inertial = (A, B)``: the body columns are ``A − B`` (the two polarised
        regressors, each (nv, n_inertial), or (n_inertial, nv) with ``transposed``),
        subtracted straight into ``out``. The friction and armature blocks are diagonal
        (``diag(q̇_r)``, ``diag(q̈_r)``, ``diag(tanh(q̇_r / v_c))``) and only their diagonal
        is written: ``out`` must hold zeros elsewhere in those blocks.
        """
        if self._inertial_only:
            np.subtract(*y_inertial, out=out)
            return
        views = (
            self._views if out is self._views_of and transposed is self._views_transposed else None
        )
        if views is None:
            views = self._views = self._column_views(out, transposed)
            self._views_of, self._views_transposed = out, transposed
        inertial, viscous, armature, coulomb = views
        np.subtract(*y_inertial, out=inertial)
        if viscous is not None:
            viscous[...] = dq_r
        if armature is not None:
            armature[...] = ddq_r
        if coulomb is not None:
            self.coulomb_sign(dq_r, out=coulomb)

    def _column_views(
        self, out: FloatArray, transposed: bool
    ) -> tuple[FloatArray, FloatArray | None, FloatArray | None, FloatArray | None]:
        """``out``'s body block and the diagonals of its friction and armature blocks:
        element (i, offset + i) of ``Y`` is a strided view of the flat buffer (stride
        p + 1 in ``Y``, nv + 1 in ``Yᵀ``). Made once per output buffer."""
        nv, n = self.nv, self.n_inertial
        flat = out.reshape(-1)
        stride = nv + 1 if transposed else self.n_params + 1
        factor = nv if transposed else 1

        def diagonal(enabled: bool, offset: int) -> FloatArray | None:
            start = offset * factor
            return flat[start : start + nv * stride : stride] if enabled else None

        return (
            out[:n] if transposed else out[:, :n],
            diagonal(self.viscous_friction, self.viscous_offset),
            diagonal(self.armature, self.armature_offset),
            diagonal(self.coulomb_friction, self.coulomb_offset),
        )


def _inertia(block: FloatArray) -> pin.Inertia:
    """A body's inertia from its 10 dynamic parameters (Pinocchio's order).

    A massless body (a tool or sensor link with zero mass or no ``<inertial>``) has no
    centre of mass: ``Inertia.FromDynamicParameters`` divides by ``m`` and returns NaN, so
    it is built directly with ``m = 0``, the first moments ignored (they are ``m c = 0``)
    and the rotational inertia about the joint frame kept.
    """
    if block[0] != 0.0:
        return pin.Inertia.FromDynamicParameters(block)
    xx, xy, yy, xz, yz, zz = block[4:10]
    rotational = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    return pin.Inertia(0.0, np.zeros(3), rotational)
