"""The Slotine–Li regressor (eq. 2) and the wrench columns of the augmented regressor (eq. 4).

The regressor ``Y(q, q̇, q̇_r, q̈_r)`` is linear in the parameter vector ``π``::

    Y π = B(q) q̈_r + C(q, q̇) q̇_r + g(q) + F q̇_r + I_a q̈_r + F_c tanh(q̇_r / v_c)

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

Parameter layout (``n_params`` columns, each named): ten per moving body, then optional
per-DOF viscous friction, armature and Coulomb blocks
(:mod:`~adaptive_interaction.dynamics.layout`).

With ``base=True`` the regressor works in base (identifiable) coordinates ``β = E π``
(:mod:`~adaptive_interaction.dynamics.base_parameters`): its columns are the base columns ``Y_b``
of the full regressor, with ``Y_b β = Y π``.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from .._validation import FloatArray, SetOnce, read_only, two_or_more_dofs, vector, zeroed_buffer
from ..errors import InvalidArgument
from ..robot import Robot
from .base_columns import BaseColumns, checked_base
from .base_parameters import BaseParameters
from .layout import ParameterLayout

__all__ = ["Regressor"]


class Regressor:
    """Slotine–Li regressor of a robot (eq. 2), with optional friction and armature columns.

    Args:
        robot: The robot.
        viscous_friction: Add a viscous-friction column per DOF (``F q̇_r``). Default: on
            when the model has non-zero ``damping``.
        armature: Add a rotor-inertia column per DOF (``I_a q̈_r``). Default: on when the
            model has non-zero ``armature``.
        coulomb_friction: Add a smooth Coulomb column per DOF (``F_c tanh(q̇_r / v_c)``, on
            the reference velocity: see :mod:`.layout`).
            Default: on when the model has non-zero ``friction``.
        coulomb_velocity: Velocity scale ``v_c`` of the smooth sign [rad/s], > 0: a
            number, or one per DOF (nv,). :func:`~adaptive_interaction.simulate` takes the
            plant's (its ``coulomb_velocity``): the controller's friction law is the
            plant's nominal one, as its ``F_c`` is the URDF's.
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

    coulomb_velocity = SetOnce()  # (the Coulomb columns' scale, made once)

    def __init__(
        self,
        robot: Robot,
        *,
        viscous_friction: bool | None = None,
        armature: bool | None = None,
        coulomb_friction: bool | None = None,
        coulomb_velocity: float | FloatArray = 0.01,
        base: bool | BaseParameters = False,
    ) -> None:
        _check_robot(robot)
        self.robot = robot
        model = robot.model
        self.model: pin.Model = model
        self.data: pin.Data = model.createData()
        layout = self._layout = ParameterLayout(
            model,
            viscous_friction=viscous_friction,
            armature=armature,
            coulomb_friction=coulomb_friction,
            coulomb_velocity=coulomb_velocity,
        )
        self.viscous_friction = layout.viscous_friction
        self.armature = layout.armature
        self.coulomb_friction = layout.coulomb_friction
        self.coulomb_velocity = layout.coulomb_velocity
        self.n_inertial = layout.n_inertial
        self.full_parameter_names: tuple[str, ...] = layout.names
        self.n_full_params: int = layout.n_params
        self.parameter_names: tuple[str, ...] = self.full_parameter_names
        self.n_params: int = layout.n_params
        self._nv = model.nv
        self._nq = model.nq
        # Work buffers (the call allocates nothing but Pinocchio's two returned matrices).
        halves = self._halves = np.zeros(2 * self._nv)  # [(q̇ + q̇_r)/2; (q̇ − q̇_r)/2]
        self._v_plus, self._v_minus = halves[: self._nv], halves[self._nv :]
        self._zero = np.zeros(self._nv)
        #: Gravity [m/s²] (3,), read now: the two copies scale it by 5/4 and 1/4 (eq. 2).
        self.gravity: FloatArray = read_only(np.array(model.gravity.linear, dtype=float))
        self._model_sum, self._data_sum = _scaled_gravity(model, 1.25)
        self._model_difference, self._data_difference = _scaled_gravity(model, 0.25)
        # Views of the matrices Pinocchio writes in its Data (column-major (nv, n_inertial);
        # their transposes are C-contiguous (n_inertial, nv), the layout of Yᵀ's rows).
        self._y_sum = self._data_sum.jointTorqueRegressor
        self._y_difference = self._data_difference.jointTorqueRegressor
        self._y_sum_t, self._y_difference_t = self._y_sum.T, self._y_difference.T
        self._shapes = ((self._nq,), (self._nv,), (self._nv,), (self._nv,))
        self._stacked = np.zeros(self._nq + 3 * self._nv)  # the inputs, for one finite check
        self._halving = _halving_matrix(self._nq, self._nv)  # stacked inputs → halves
        self._out_shape = (self._nv, self.n_params)
        self.base: BaseParameters | None = None
        self._base_columns: BaseColumns | None = None
        if base is not False:
            self._use_base(base)

    def _use_base(self, base: bool | BaseParameters) -> None:
        """Switch to base coordinates (called once, by the constructor)."""
        base = checked_base(base, self)
        # Dependent columns of a lifted π keep the URDF's values (apply_parameters).
        self._reference = self._layout.read(self.model)
        self.base = base
        self.n_params = base.n_base
        self._out_shape = (self._nv, self.n_params)
        self.parameter_names = base.names
        self._base_columns = BaseColumns(base, self._layout)

    # ------------------------------------------------------------------ parameters
    def true_parameters(self) -> FloatArray:
        """Parameter vector ``π`` of the robot's model (URDF inertias, friction, armature);
        ``β = E π`` with ``base``."""
        return self.parameters_of(self.model)

    def parameters_of(self, model: pin.Model) -> FloatArray:
        """Parameter vector ``π`` of another model with the same structure (e.g. with
        payload); ``β = E π`` with ``base``."""
        theta = self._layout.read(model)
        return theta if self.base is None else self.base.project(theta)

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
        self._layout.write(theta, model)

    def coulomb_sign(self, velocity: FloatArray, out: FloatArray | None = None) -> FloatArray:
        """Smooth sign ``tanh(v / v_c)`` (nv,) of a velocity ``v`` (Coulomb columns: ``q̇_r``)."""
        return self._layout.coulomb_sign(velocity, out)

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
        if not _valid_inputs(q, dq, dq_r, ddq_r, self._shapes, self._stacked):
            q, dq, dq_r, ddq_r = self._checked(q, dq, dq_r, ddq_r)
            out = zeroed_buffer("out", out, self._out_shape)
            self.evaluate(q, dq, dq_r, ddq_r, out)
            return out
        out = zeroed_buffer("out", out, self._out_shape)
        # The halves from the stacked inputs in one product: ½ q̇ ± ½ q̇_r are exact
        # products and one rounding, the same values as (q̇ ± q̇_r) · ½ in evaluate.
        self._halving.dot(self._stacked, out=self._halves)
        self.evaluate_polarized(q, dq, dq_r, ddq_r, self._v_plus, self._v_minus, out)
        return out

    def evaluate(
        self, q: FloatArray, dq: FloatArray, dq_r: FloatArray, ddq_r: FloatArray, out: FloatArray
    ) -> None:
        """Write ``Y`` into ``out`` with no input checks.

        ``out`` must be a zero-initialised (nv, n_params) C-contiguous array that only this
        method writes: the friction and armature blocks are diagonal and their off-diagonal
        zeros are never touched again.
        """
        self.evaluate_polarized(q, dq, dq_r, ddq_r, *self._halves_of(dq, dq_r), out)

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
        pair = self._inertial_block(q, ddq_r, half_sum, half_difference)
        if self._base_columns is None:
            if transposed:
                pair = (self._y_sum_t, self._y_difference_t)
            self._layout.write_columns(pair, dq, dq_r, ddq_r, out, transposed)
        else:  # base columns by gathers into `out` (BaseColumns)
            self._base_columns.write(pair, dq, dq_r, ddq_r, out, transposed)

    def evaluate_full(
        self, q: FloatArray, dq: FloatArray, dq_r: FloatArray, ddq_r: FloatArray, out: FloatArray
    ) -> None:
        """Write the full regressor ``Y`` (nv, n_full_params) into ``out``, even with
        ``base``; no input checks, same contract on ``out`` as :meth:`evaluate` without
        ``base``."""
        pair = self._inertial_block(q, ddq_r, *self._halves_of(dq, dq_r))
        self._layout.write_columns(pair, dq, dq_r, ddq_r, out, False)

    def _halves_of(self, dq: FloatArray, dq_r: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``(q̇ + q̇_r)/2`` and ``(q̇ − q̇_r)/2`` (nv,), in the regressor's buffers."""
        half_sum, half_difference = self._v_plus, self._v_minus
        np.add(dq, dq_r, out=half_sum)
        half_sum *= 0.5
        np.subtract(dq, dq_r, out=half_difference)
        half_difference *= 0.5
        return half_sum, half_difference

    def _inertial_block(
        self, q: FloatArray, ddq_r: FloatArray, half_sum: FloatArray, half_difference: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """The two Pinocchio calls of the body-parameter columns; the caller subtracts them
        straight into its output. Each writes its matrix into its ``Data`` (column-major,
        read through the views ``_y_sum``, ``_y_difference``, whose transposes suit ``Yᵀ``)
        and returns a C-ordered copy (which suits ``Y``: a ufunc between mixed orders costs
        three times as much)."""
        return (
            pin.computeJointTorqueRegressor(self._model_sum, self._data_sum, q, half_sum, ddq_r),
            pin.computeJointTorqueRegressor(
                self._model_difference, self._data_difference, q, half_difference, self._zero
            ),
        )

    def _checked(
        self, q: FloatArray, dq: FloatArray, dq_r: FloatArray, ddq_r: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        return (
            vector("q", q, self._nq),
            vector("dq", dq, self._nv),
            vector("dq_r", dq_r, self._nv),
            vector("ddq_r", ddq_r, self._nv),
        )


def _valid_inputs(
    q: FloatArray,
    dq: FloatArray,
    dq_r: FloatArray,
    ddq_r: FloatArray,
    shapes: tuple[tuple[int, ...], ...],
    stacked: FloatArray,
) -> bool:
    """The call's fast path: float64 arrays of ``shapes`` whose entries are all finite.
    ``False`` sends them through the full checks (:func:`~.._validation.vector`), also for
    a huge finite entry whose square overflows the one sum of squares taken here."""
    try:
        if (q.shape, dq.shape, dq_r.shape, ddq_r.shape) != shapes or not (
            q.dtype == dq.dtype == dq_r.dtype == ddq_r.dtype == _FLOAT64
        ):
            return False
    except AttributeError:
        return False
    np.concatenate((q, dq, dq_r, ddq_r), out=stacked)
    return math.isfinite(stacked.dot(stacked))


_FLOAT64 = np.dtype(np.float64)


def _halving_matrix(nq: int, nv: int) -> FloatArray:
    """``H`` with ``H [q; q̇; q̇_r; q̈_r] = [(q̇ + q̇_r)/2; (q̇ − q̇_r)/2]``, shape (2nv, nq + 3nv)."""
    half = 0.5 * np.eye(nv)
    H = np.zeros((2 * nv, nq + 3 * nv))
    H[:nv, nq : nq + nv], H[:nv, nq + nv : nq + 2 * nv] = half, half
    H[nv:, nq : nq + nv], H[nv:, nq + nv : nq + 2 * nv] = half, -half
    return H


def _scaled_gravity(model: pin.Model, factor: float) -> tuple[pin.Model, pin.Data]:
    scaled = model.copy()
    gravity = scaled.gravity
    gravity.linear = factor * np.asarray(model.gravity.linear)
    scaled.gravity = gravity
    return scaled, scaled.createData()


def _check_robot(robot: object) -> None:
    """A :class:`Robot` with at least two degrees of freedom."""
    if not isinstance(robot, Robot):
        raise InvalidArgument("robot", "an adaptive_interaction.Robot", type(robot).__name__)
    two_or_more_dofs(robot.name, robot.nv)
