"""The Slotine–Li regressor (eq. 2) and the wrench columns of the augmented regressor (eq. 4).

The regressor ``Y(q, q̇, q̇_r, q̈_r)`` is linear in the parameter vector ``π``::

    Y π = B(q) q̈_r + C(q, q̇) q̇_r + g(q) + F q̇_r + I_a q̈_r + F_c s(q̇)

with ``C`` the Christoffel-consistent Coriolis matrix (``Ḃ − 2C`` skew-symmetric; the
Lyapunov argument (9)–(10) needs it). Pinocchio's
:func:`pinocchio.computeJointTorqueRegressor` gives the regressor ``Y_rnea(q, v, a)`` of
``B a + C(q, v) v + g`` for a single velocity. Since ``c(v, w) = C(q, v) w`` is a symmetric
bilinear form, polarisation yields the mixed term from two calls::

    Y_SL = 5/4 · Y_rnea(q, (q̇ + q̇_r)/√5, 4/5 · q̈_r) − 1/4 · Y_rnea(q, q̇ − q̇_r, 0)

(the gravity columns appear with weight 5/4 − 1/4 = 1, the inertia columns with
5/4 · 4/5 = 1, and ``1/4 [c(q̇+q̇_r) − c(q̇−q̇_r)] = c(q̇, q̇_r)``). The weights are folded
into the calls (gravity scaled in two model copies, velocities halved), so the two
matrices only need one subtraction.

Parameter layout (``n_params`` columns, each named):

* per moving body, Pinocchio's dynamic parameters of the body about its joint frame:
  ``[m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`` (``Inertia.toDynamicParameters``);
* optionally per degree of freedom, viscous friction ``fv`` (column ``diag(q̇_r)``), rotor
  inertia / armature ``Ia`` (column ``diag(q̈_r)``) and Coulomb friction ``fc`` (column
  ``diag(tanh(q̇ / v_c))``, a smooth sign).

With ``base=True`` the regressor works in base (identifiable) coordinates ``β = E π``
(:mod:`~adaptive_interaction.dynamics.base_parameters`): its columns are the base columns ``Y_b``
of the full regressor, with ``Y_b β = Y π``.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import pinocchio as pin

from .._validation import FloatArray, output_buffer, positive_scalar, vector
from ..errors import InvalidArgument
from ..robot import Robot
from .base_parameters import BaseParameters
from .wrench import wrench_indices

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


class Regressor:
    """Slotine–Li regressor of a robot (eq. 2), with optional friction and armature columns.

    Args:
        robot: The robot.
        viscous_friction: Add a viscous-friction column per DOF (``F q̇_r``). Default: on
            when the model has non-zero ``damping``.
        armature: Add a rotor-inertia column per DOF (``I_a q̈_r``). Default: on when the
            model has non-zero ``armature``.
        coulomb_friction: Add a smooth Coulomb column per DOF (``F_c tanh(q̇ / v_c)``).
            Default: on when the model has non-zero ``friction``.
        coulomb_velocity: Velocity scale ``v_c`` of the smooth sign [rad/s], > 0.
        base: Work in base parameters ``β = E π``: ``True`` computes them with
            :meth:`BaseParameters.of` (default samples, tolerance and seed); a
            :class:`BaseParameters` built from a regressor with the same columns is used
            as given. Default ``False``: the full vector ``π``.

    Attributes:
        robot: The robot.
        n_params: Number of parameters ``p`` (``n_base`` with ``base``).
        parameter_names: Name of each parameter, e.g. ``"link2.m"``, ``"joint1.fv"``; with
            ``base``, the combinations, e.g. ``"link2.Izz + 0.25 link3.m"``.
        n_full_params: Number of parameters of the full vector ``π``.
        full_parameter_names: Names of the full vector ``π``.
        base: The :class:`BaseParameters`, or ``None`` for the full vector.

    With ``base``, every method speaks base coordinates: ``Y`` is ``Y_b`` (nv, n_base),
    :meth:`true_parameters` and :meth:`parameters_of` return ``β``, and
    :meth:`apply_parameters` writes the full ``π`` with ``E π = β`` that keeps the
    robot's URDF values on the dependent columns (so RNEA on that model equals ``Y_b β``).
    """

    def __init__(
        self,
        robot: Robot,
        *,
        viscous_friction: bool | None = None,
        armature: bool | None = None,
        coulomb_friction: bool | None = None,
        coulomb_velocity: float = 0.01,
        base: bool | BaseParameters = False,
    ) -> None:
        if not isinstance(robot, Robot):
            raise InvalidArgument("robot", "an adaptive_interaction.Robot", type(robot).__name__)
        self.robot = robot
        model = robot.model
        self.model: pin.Model = model
        self.data: pin.Data = model.createData()
        nv, n_bodies = model.nv, model.njoints - 1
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
        self.coulomb_velocity = positive_scalar("coulomb_velocity", coulomb_velocity)

        names = [f"{body}.{p}" for body in body_names(model) for p in BODY_PARAMETER_NAMES]
        self.n_inertial = 10 * n_bodies
        offset = self.n_inertial
        self._viscous_offset = self._armature_offset = self._coulomb_offset = -1
        for enabled, suffix, attr in (
            (self.viscous_friction, "fv", "_viscous_offset"),
            (self.armature, "Ia", "_armature_offset"),
            (self.coulomb_friction, "fc", "_coulomb_offset"),
        ):
            if enabled:
                setattr(self, attr, offset)
                names.extend(f"{dof}.{suffix}" for dof in dof_names(model))
                offset += nv
        self.full_parameter_names: tuple[str, ...] = tuple(names)
        self.n_full_params: int = offset
        self.parameter_names: tuple[str, ...] = self.full_parameter_names
        self.n_params: int = offset
        self._nv = nv
        self._nq = model.nq
        # Work buffers (the call allocates nothing but Pinocchio's two returned matrices).
        self._v_plus = np.zeros(nv)
        self._v_minus = np.zeros(nv)
        self._zero = np.zeros(nv)
        self._inertial_only = self.n_full_params == self.n_inertial
        # Two copies of the model with gravity scaled by 5/4 and 1/4 (polarisation weights).
        self._model_sum, self._data_sum = _scaled_gravity(model, 1.25)
        self._model_difference, self._data_difference = _scaled_gravity(model, 0.25)
        self.base: BaseParameters | None = None
        self._base_indices: np.ndarray | None = None
        if base is not False:
            self._use_base(base)

    def _use_base(self, base: bool | BaseParameters) -> None:
        """Switch to base coordinates (called once, by the constructor)."""
        if base is True:
            base = BaseParameters.of(self)
        elif not isinstance(base, BaseParameters):
            raise InvalidArgument("base", "True, False or a BaseParameters", repr(base))
        elif base.full_names != self.full_parameter_names:
            raise InvalidArgument(
                "base",
                f"BaseParameters of a regressor with the columns {self.full_parameter_names}",
                f"one with the columns {base.full_names}",
            )
        # Dependent columns of a lifted π keep the URDF's values (apply_parameters).
        self._reference = self._full_parameters_of(self.model)
        self.base = base
        self._base_indices = np.asarray(base.indices, dtype=np.intp)
        self.n_params = base.n_base
        self.parameter_names = base.names
        # Y: the full regressor is written into `_full` (whose off-diagonal friction entries
        # stay zero), then its base columns are gathered out of it. Yᵀ (the control step's
        # path): the inertial base rows are gathered straight from Pinocchio's matrix and
        # the diagonal entries of the friction base rows written in place, as without base.
        nv = self._nv
        self._full = np.zeros((nv, self.n_full_params))
        indices = self._base_indices
        base_inertial = indices[indices < self.n_inertial]
        self._n_base_inertial = int(base_inertial.size)
        # Flat indices into Pinocchio's C-ordered (nv, n_inertial) block of the entries of
        # Y_bᵀ's inertial rows: one `take` transposes and selects.
        self._inertial_gather = np.ascontiguousarray(
            np.arange(nv, dtype=np.intp)[None, :] * self.n_inertial + base_inertial[:, None]
        )
        row_of = {int(column): row for row, column in enumerate(indices)}
        # Per friction block with base columns: (source: 0 q̇_r, 1 q̈_r, 2 Coulomb sign; the
        # first flat index of the block when all of it is base, else the flat indices,
        # DOFs and a buffer of its base entries).
        self._friction_plan: list[tuple[int, int, np.ndarray, np.ndarray, np.ndarray]] = []
        empty = np.zeros(0, dtype=np.intp)
        for source, (enabled, offset) in enumerate(
            (
                (self.viscous_friction, self._viscous_offset),
                (self.armature, self._armature_offset),
                (self.coulomb_friction, self._coulomb_offset),
            )
        ):
            entries = [
                (row_of[offset + i], i) for i in range(nv) if enabled and offset + i in row_of
            ]
            if len(entries) == nv:
                self._friction_plan.append((source, entries[0][0] * nv, empty, empty, empty))
            elif entries:
                positions = np.array([row * nv + i for row, i in entries], dtype=np.intp)
                dofs = np.array([i for _, i in entries], dtype=np.intp)
                self._friction_plan.append((source, -1, positions, dofs, np.zeros(dofs.size)))
        self._friction_values = np.zeros(nv)

    # ------------------------------------------------------------------ parameters
    def true_parameters(self) -> FloatArray:
        """Parameter vector ``π`` of the robot's model (URDF inertias, friction, armature);
        ``β = E π`` with ``base``."""
        return self.parameters_of(self.model)

    def parameters_of(self, model: pin.Model) -> FloatArray:
        """Parameter vector ``π`` of another model with the same structure (e.g. with
        payload); ``β = E π`` with ``base``."""
        theta = self._full_parameters_of(model)
        return theta if self.base is None else self.base.project(theta)

    def _check_model(self, model: pin.Model) -> None:
        if not isinstance(model, pin.Model):
            raise InvalidArgument("model", "a pinocchio.Model", type(model).__name__)
        if model.njoints != self.model.njoints or model.nv != self._nv:
            raise InvalidArgument(
                "model", f"a model with {self.model.njoints} joints", f"{model.njoints} joints"
            )

    def _full_parameters_of(self, model: pin.Model) -> FloatArray:
        self._check_model(model)
        parts = [model.inertias[j].toDynamicParameters() for j in range(1, model.njoints)]
        if self.viscous_friction:
            parts.append(np.asarray(model.damping, dtype=float))
        if self.armature:
            parts.append(np.asarray(model.armature, dtype=float))
        if self.coulomb_friction:
            parts.append(np.asarray(model.friction, dtype=float))
        return np.concatenate(parts)

    def apply_parameters(self, parameters: FloatArray, model: pin.Model) -> None:
        """Write ``π`` into ``model`` (inertias, damping, armature, friction), in place.

        Blocks that are not parameters are set to zero in ``model`` so that its inverse
        dynamics equals ``Y π`` exactly. Used to evaluate ``Y π`` by RNEA (eq. 14).

        With ``base``, ``parameters`` is ``β`` and the model receives
        ``π = base.lift(β, reference=URDF π)``: any ``π`` with ``E π = β`` gives the torque
        ``Y π = Y_b β``; this one differs from the URDF only in the base columns.
        """
        theta = vector("parameters", parameters, self.n_params)
        if self.base is not None:
            theta = self.base.lift(theta, self._reference)
        self._check_model(model)
        for j in range(1, model.njoints):
            block = theta[10 * (j - 1) : 10 * j]
            model.inertias[j] = pin.Inertia.FromDynamicParameters(block)
        nv = self._nv
        zeros = np.zeros(nv)
        model.damping = (
            theta[self._viscous_offset : self._viscous_offset + nv].copy()
            if self.viscous_friction
            else zeros
        )
        model.armature = (
            theta[self._armature_offset : self._armature_offset + nv].copy()
            if self.armature
            else zeros
        )
        model.friction = (
            theta[self._coulomb_offset : self._coulomb_offset + nv].copy()
            if self.coulomb_friction
            else zeros
        )

    def coulomb_sign(self, dq: FloatArray, out: FloatArray | None = None) -> FloatArray:
        """Smooth sign ``tanh(q̇ / v_c)`` used by the Coulomb columns, shape (nv,)."""
        out = np.empty(self._nv) if out is None else out
        np.multiply(dq, 1.0 / self.coulomb_velocity, out=out)
        return np.tanh(out, out=out)

    # ------------------------------------------------------------------ evaluation
    def __call__(
        self,
        q: FloatArray,
        dq: FloatArray,
        dq_r: FloatArray,
        ddq_r: FloatArray,
        out: FloatArray | None = None,
    ) -> FloatArray:
        """Evaluate ``Y(q, q̇, q̇_r, q̈_r)`` (eq. 2).

        Args:
            q: Joint configuration, shape (nq,) [rad or m].
            dq: Joint velocity ``q̇``, shape (nv,) [rad/s].
            dq_r: Reference velocity ``q̇_r``, shape (nv,) [rad/s].
            ddq_r: Reference acceleration ``q̈_r``, shape (nv,) [rad/s²].
            out: Optional C-contiguous float64 (nv, n_params) array to write into.

        Returns:
            ``Y``, shape (nv, n_params): ``Y π`` is a torque [N m].
        """
        q, dq, dq_r, ddq_r = self._checked(q, dq, dq_r, ddq_r)
        if out is None:
            out = np.zeros((self._nv, self.n_params))
        else:
            output_buffer("out", out, (self._nv, self.n_params))[...] = 0.0
        self.evaluate(q, dq, dq_r, ddq_r, out)
        return out

    def evaluate(
        self, q: FloatArray, dq: FloatArray, dq_r: FloatArray, ddq_r: FloatArray, out: FloatArray
    ) -> None:
        """Write ``Y`` into ``out`` with no input checks.

        ``out`` must be a zero-initialised (nv, n_params) C-contiguous array that only this
        method writes: the friction and armature blocks are diagonal and their off-diagonal
        zeros are never touched again.
        """
        half_sum, half_difference = self._v_plus, self._v_minus
        np.add(dq, dq_r, out=half_sum)
        half_sum *= 0.5
        np.subtract(dq, dq_r, out=half_difference)
        half_difference *= 0.5
        self.evaluate_polarized(q, dq, dq_r, ddq_r, half_sum, half_difference, out)

    def evaluate_polarized(
        self,
        q: FloatArray,
        dq: FloatArray,
        dq_r: FloatArray,
        ddq_r: FloatArray,
        half_sum: FloatArray,
        half_difference: FloatArray,
        out: FloatArray,
        transposed: bool = False,
    ) -> None:
        """:meth:`evaluate` given ``(q̇ + q̇_r)/2`` and ``(q̇ − q̇_r)/2`` (the control step's path).

        With ``transposed``, ``out`` is a C-contiguous (n_params, nv) array and receives ``Yᵀ``.

        The polarisation weights of the module docstring are folded into the calls: with
        ``Y_γ`` the regressor of a model whose gravity is scaled by ``γ``,
        ``Y_SL = Y_{5/4}(q, (q̇+q̇_r)/2, q̈_r) − Y_{1/4}(q, (q̇−q̇_r)/2, 0)``, since
        ``5/4 · c(v/√5·…)`` and ``1/4 · c(v)`` equal ``c(v/2)`` by homogeneity.
        """
        y = self._inertial_block(q, ddq_r, half_sum, half_difference)
        if self._base_indices is None:
            self._write(y, dq, dq_r, ddq_r, out, transposed)
            return
        # Base columns by gathers into `out` (see _use_base). The ndarray method `take`
        # costs a fraction of the `np.take` wrapper; mode="clip" keeps it from buffering
        # `out` (the indices are valid).
        if transposed:
            self._write_base_transposed(y, dq, dq_r, ddq_r, out)
        else:
            self._write(y, dq, dq_r, ddq_r, self._full, False)
            self._full.take(self._base_indices, axis=1, out=out, mode="clip")

    def evaluate_full(
        self, q: FloatArray, dq: FloatArray, dq_r: FloatArray, ddq_r: FloatArray, out: FloatArray
    ) -> None:
        """Write the full regressor ``Y`` (nv, n_full_params) into ``out``, even with
        ``base``; no input checks, same contract on ``out`` as :meth:`evaluate` without
        ``base``."""
        half_sum, half_difference = self._v_plus, self._v_minus
        np.add(dq, dq_r, out=half_sum)
        half_sum *= 0.5
        np.subtract(dq, dq_r, out=half_difference)
        half_difference *= 0.5
        y = self._inertial_block(q, ddq_r, half_sum, half_difference)
        self._write(y, dq, dq_r, ddq_r, out, False)

    def _inertial_block(
        self, q: FloatArray, ddq_r: FloatArray, half_sum: FloatArray, half_difference: FloatArray
    ) -> FloatArray:
        """The body-parameter columns: two Pinocchio calls and one in-place subtraction on
        their fresh, contiguous arrays (ufuncs writing into a non-contiguous block of the
        output would allocate internal buffers)."""
        y = pin.computeJointTorqueRegressor(self._model_sum, self._data_sum, q, half_sum, ddq_r)
        y -= pin.computeJointTorqueRegressor(
            self._model_difference, self._data_difference, q, half_difference, self._zero
        )
        return y

    def _write(
        self,
        y_inertial: FloatArray,
        dq: FloatArray,
        dq_r: FloatArray,
        ddq_r: FloatArray,
        out: FloatArray,
        transposed: bool,
    ) -> None:
        nv, n = self._nv, self.n_inertial
        if transposed:
            out[:n] = y_inertial.T
        else:
            out[:, :n] = y_inertial
        if self._inertial_only:
            return
        # Diagonal blocks: element (i, offset + i) of Y, i.e. a strided view of the flat
        # buffer (stride p + 1 in Y, nv + 1 in Yᵀ).
        flat = out.reshape(-1)
        stride = nv + 1 if transposed else self.n_full_params + 1
        factor = nv if transposed else 1
        for enabled, offset, values in (
            (self.viscous_friction, self._viscous_offset, dq_r),
            (self.armature, self._armature_offset, ddq_r),
        ):
            if enabled:
                start = offset * factor
                flat[start : start + nv * stride : stride] = values
        if self.coulomb_friction:
            start = self._coulomb_offset * factor
            self.coulomb_sign(dq, out=flat[start : start + nv * stride : stride])

    def _write_base_transposed(
        self,
        y_inertial: FloatArray,
        dq: FloatArray,
        dq_r: FloatArray,
        ddq_r: FloatArray,
        out: FloatArray,
    ) -> None:
        """``Y_bᵀ`` into ``out`` (n_base, nv): a gather of the inertial rows, no full ``Yᵀ``
        copy; the friction rows' diagonal entries in place (their other entries stay zero,
        as in :meth:`evaluate`'s contract)."""
        y_inertial.take(self._inertial_gather, out=out[: self._n_base_inertial], mode="clip")
        if not self._friction_plan:
            return
        nv = self._nv
        flat = out.reshape(-1)
        stride = nv + 1
        for source, start, positions, dofs, buffer in self._friction_plan:
            if start >= 0:
                block = flat[start : start + nv * stride : stride]
                if source == 0:
                    block[...] = dq_r
                elif source == 1:
                    block[...] = ddq_r
                else:
                    self.coulomb_sign(dq, out=block)
            else:
                values = (
                    dq_r
                    if source == 0
                    else ddq_r
                    if source == 1
                    else self.coulomb_sign(dq, out=self._friction_values)
                )
                flat[positions] = values.take(dofs, out=buffer, mode="clip")

    def augmented(
        self,
        q: FloatArray,
        dq: FloatArray,
        dq_r: FloatArray,
        ddq_r: FloatArray,
        wrench: tuple[str, ...] | None = None,
    ) -> FloatArray:
        """Augmented regressor ``Y_a = [Y, Jᵀ Sᵀ]`` (eq. 4), shape (nv, n_params + r).

        ``Y_a [π; S h]`` is the torque of eq. (3); ``S`` selects the ``wrench`` components
        (default: the robot's) of the world-aligned wrench at the tip frame.
        """
        indices = wrench_indices(self.robot.wrench if wrench is None else wrench)
        q = vector("q", q, self._nq)
        Y = self(q, dq, dq_r, ddq_r)
        J = pin.computeFrameJacobian(
            self.model, self.data, q, self.robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED
        )
        return np.hstack([Y, J[list(indices)].T])

    def column_energy(
        self, samples: Iterable[tuple[FloatArray, FloatArray, FloatArray]]
    ) -> FloatArray:
        """Mean square of each regressor column along ``(q, q̇, q̈)`` samples, shape (n_params,).

        Evaluated with ``q̇_r = q̇`` and ``q̈_r = q̈`` (perfect tracking). Dividing it by a rate
        gives a diagonal ``K_π`` that equalises the adaptation speed of all parameters
        (a diagonal Gauss–Newton preconditioner of law (8)).
        """
        total = np.zeros(self.n_params)
        count = 0
        Y = np.zeros((self._nv, self.n_params))
        for q, dq, ddq in samples:
            q, dq, _, ddq = self._checked(q, dq, dq, ddq)
            self.evaluate(q, dq, dq, ddq, Y)
            total += np.einsum("ij,ij->j", Y, Y)
            count += 1
        if count == 0:
            raise InvalidArgument("samples", "at least one (q, dq, ddq) sample", "none")
        return total / count

    def information_matrix(
        self,
        samples: Iterable[tuple[FloatArray, FloatArray, FloatArray]],
        weights: FloatArray | None = None,
    ) -> FloatArray:
        """Mean ``Yᵀ W Y`` along ``(q, q̇, q̈)`` samples, shape (n_params, n_params) (eq. 12).

        Evaluated with ``q̇_r = q̇``, ``q̈_r = q̈`` (perfect tracking of the samples).
        ``weights`` is the diagonal of ``W`` (nv,), default ones. With ``W = (K_D + F)⁻¹``
        it is the matrix that sets the speed of law (8) per direction, since the tracking
        error settles at ``σ ≈ −(K_D + F)⁻¹ Y π̃``.
        """
        w = np.ones(self._nv) if weights is None else vector("weights", weights, self._nv)
        total = np.zeros((self.n_params, self.n_params))
        count = 0
        Y = np.zeros((self._nv, self.n_params))
        for q, dq, ddq in samples:
            q, dq, _, ddq = self._checked(q, dq, dq, ddq)
            self.evaluate(q, dq, dq, ddq, Y)
            total += Y.T @ (w[:, None] * Y)
            count += 1
        if count == 0:
            raise InvalidArgument("samples", "at least one (q, dq, ddq) sample", "none")
        return total / count

    def _checked(
        self, q: FloatArray, dq: FloatArray, dq_r: FloatArray, ddq_r: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        return (
            vector("q", q, self._nq),
            vector("dq", dq, self._nv),
            vector("dq_r", dq_r, self._nv),
            vector("ddq_r", ddq_r, self._nv),
        )


def _scaled_gravity(model: pin.Model, factor: float) -> tuple[pin.Model, pin.Data]:
    scaled = model.copy()
    gravity = scaled.gravity
    gravity.linear = factor * np.asarray(model.gravity.linear)
    scaled.gravity = gravity
    return scaled, scaled.createData()


def excited_columns(information: FloatArray) -> tuple[FloatArray, np.ndarray]:
    """Column scales ``√M_ii`` of an information matrix and the mask of excited columns.

    A column counts as excited when its mean square exceeds 1e-12 of the largest; the
    scale of an unexcited column is set to the largest one (so dividing by it is safe).
    """
    diagonal = np.diag(information)
    largest = float(diagonal.max()) if diagonal.size else 0.0
    excited = diagonal > 1e-12 * max(largest, 1e-300)
    return np.sqrt(np.where(excited, diagonal, largest or 1.0)), excited
