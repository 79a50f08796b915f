"""The adaptive interaction controller: control law (7) with estimation laws (8) and (15).

With tracking errors ``q̃ = q_d − q``, ``σ = q̃̇ + Λ q̃``, ``q̇_r = q̇_d + Λ q̃``,
``q̈_r = q̈_d + Λ q̃̇``, the torque is (eq. 7)::

    u = Y(q, q̇, q̇_r, q̈_r) π̂ + Jᵀ Sᵀ ĥ + K_D σ  =  Y_a π̂_a + K_D σ

and the estimates move, depending on the phase, by

* ``free`` (eq. 8): ``π̂̇ = K_π⁻¹ Yᵀ σ`` and ``ĥ̇ = K_h⁻¹ S J σ`` (all of ``π̂_a`` adapts);
* ``contact`` (eqs. 14–15): ``π̂`` frozen, ``ĥ̇ = K_h⁻¹ S J σ``; with ``π̂`` frozen,
  ``Y π̂`` is an inverse-dynamics evaluation, so the step uses two RNEA passes on a model
  holding ``π̂`` instead of the regressor;
* ``fixed``: nothing adapts;
* ``identify``: ``π̂̇ = K_π⁻¹ Yᵀ σ`` with ``ĥ`` held (law (8) without the wrench rows, for
  free motion where ``h = 0`` is known).

``J`` is the tip frame's world-aligned Jacobian and ``S`` selects the estimated wrench
components, so ``ĥ`` is the wrench the robot exerts on the environment at the tip, in
world-aligned axes, ``[f; m]`` [N; N m]. The estimates are integrated by Euler steps
over the step ``dt`` (semi-implicitly, see :meth:`AdaptiveInteractionController.step`).
Along closed-loop solutions on the exact model, ``V`` of (9) / (16)
decreases as ``V̇ = −σᵀ (K_D + F) σ`` (eq. 10).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ._validation import FloatArray, positive_diagonal, positive_scalar, vector
from .errors import InvalidArgument, NonFiniteTorque, NonFiniteValue
from .regressor import Regressor, wrench_indices

_INV_SQRT5 = 1.0 / math.sqrt(5.0)


class Phase(str, Enum):
    """Which estimation law runs."""

    FREE = "free"
    """Law (8): the dynamic parameters and the wrench adapt."""
    CONTACT = "contact"
    """Laws (14)–(15): parameters frozen, only the wrench adapts."""
    FIXED = "fixed"
    """No adaptation: a fixed-parameter Slotine–Li controller."""
    IDENTIFY = "identify"
    """Law (8) on ``π̂`` alone, ``ĥ`` held: identification in free space, where ``h = 0``
    is known. (In law (8) proper the wrench block absorbs a payload's weight, which is
    statically identical to a constant force at the tip; see the README.)"""

    @classmethod
    def parse(cls, value: Any, argument: str = "phase") -> Phase:
        """Return the phase named by ``value`` (a :class:`Phase` or its string)."""
        try:
            return cls(value)
        except ValueError as error:
            raise InvalidArgument(
                argument, f"one of {[p.value for p in cls]}", repr(value)
            ) from error


def _check_gain(name: str, value: ArrayLike, allow_matrix: bool = False) -> None:
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as error:
        raise InvalidArgument(name, "a positive scalar or array", repr(value)) from error
    if not np.all(np.isfinite(array)):
        raise InvalidArgument(name, "finite values", array)
    if allow_matrix and array.ndim == 2:
        if array.shape[0] != array.shape[1] or not np.allclose(array, array.T, rtol=1e-12):
            raise InvalidArgument(name, "a symmetric square matrix", f"shape {array.shape}")
        try:
            np.linalg.cholesky(array)
        except np.linalg.LinAlgError as error:
            raise InvalidArgument(
                name, "a positive definite matrix", "a matrix that is not"
            ) from error
        return
    if array.ndim > 1 or array.size == 0:
        raise InvalidArgument(name, "a positive scalar or a 1-D array of positive values", array)
    if np.any(array <= 0):
        raise InvalidArgument(name, "strictly positive finite values", array)


@dataclass(frozen=True)
class Gains:
    """Controller gains, with the paper's meaning (Table 3). Scalars or diagonals.

    Attributes:
        k_d: ``K_D``, damping on ``σ`` [N m s/rad], shape () or (nv,).
        lam: ``Λ``, slope of the sliding variable ``σ = q̃̇ + Λ q̃`` [1/s], shape () or (nv,).
        k_pi: ``K_π``, the parameter block of ``K_πa`` in (8) (larger is slower adaptation):
            shape (), (n_params,) or a symmetric positive definite (n_params, n_params)
            matrix (see :func:`adaptation_gain`).
        k_h: ``K_h``, the wrench block of ``K_πa`` in (8) and the gain of (15), shape () or
            (r,); ``ĥ̇ = K_h⁻¹ S J σ`` so ``K_h`` is in [N s/m per N]. Table 3: ``5e-4``.
    """

    k_d: ArrayLike = 10.0
    lam: ArrayLike = 10.0
    k_pi: ArrayLike = 1.0
    k_h: ArrayLike = 5e-4

    def __post_init__(self) -> None:
        for name in ("k_d", "lam", "k_pi", "k_h"):
            _check_gain(f"gains.{name}", getattr(self, name), allow_matrix=name == "k_pi")


class AdaptiveInteractionController:
    """Slotine–Li adaptive controller with contact-wrench estimation (eqs. 7, 8, 14, 15).

    Args:
        regressor: The robot's :class:`~adaptive_interaction.regressor.Regressor`.
        wrench: Estimated wrench components, names from ``"fx" "fy" "fz" "mx" "my" "mz"``
            (world-aligned, at the tip frame). Default: the robot's (forces, or ``fx, fz``
            for the planar paper arm).
        gains: :class:`Gains`; default Table 3 of the paper.
        initial_parameters: ``π̂(0)``, shape (n_params,); default the URDF's parameters.
        initial_wrench: ``ĥ(0)``, the full 6-vector [N, N m]; default zero. Components that
            are not estimated are ignored.
        phase: Initial phase, ``"free"``, ``"contact"``, ``"fixed"`` or ``"identify"``.

    The library's own code allocates nothing per step (only Pinocchio's bindings return
    fresh arrays); the torque is returned in an internal buffer that the next step
    overwrites (copy it to keep it).
    """

    def __init__(
        self,
        regressor: Regressor,
        wrench: tuple[str, ...] | list[str] | None = None,
        gains: Gains | None = None,
        initial_parameters: ArrayLike | None = None,
        initial_wrench: ArrayLike | None = None,
        phase: Phase | str = Phase.FREE,
    ) -> None:
        if not isinstance(regressor, Regressor):
            raise InvalidArgument(
                "regressor", "an adaptive_interaction.Regressor", type(regressor).__name__
            )
        gains = Gains() if gains is None else gains
        if not isinstance(gains, Gains):
            raise InvalidArgument("gains", "an adaptive_interaction.Gains", type(gains).__name__)
        self.regressor = regressor
        self.robot = regressor.robot
        model = regressor.model
        self.model: pin.Model = model
        self.data: pin.Data = model.createData()
        nv, p = model.nv, regressor.n_params
        self.nv, self.n_params = nv, p
        self.wrench: tuple[str, ...] = tuple(self.robot.wrench if wrench is None else wrench)
        self.wrench_indices = wrench_indices(self.wrench)
        r = len(self.wrench_indices)
        first = self.wrench_indices[0]
        contiguous = self.wrench_indices == tuple(range(first, first + r))
        self._wrench_slice = slice(first, first + r) if contiguous else None
        self._index_list = list(self.wrench_indices)
        self._tip = self.robot.tip_frame_id
        self._vector_error = model.nq == nv and all(
            model.joints[j].shortname() in _VECTOR_JOINTS for j in range(1, model.njoints)
        )
        self._input_shapes = ((model.nq,), (nv,), (model.nq,), (nv,), (nv,))

        self.gains = gains
        self._k_d = positive_diagonal("gains.k_d", gains.k_d, nv)
        self._lam = positive_diagonal("gains.lam", gains.lam, nv)
        k_pi = np.asarray(gains.k_pi, dtype=float)
        self._k_pi_matrix = k_pi.ndim == 2
        if self._k_pi_matrix:
            if k_pi.shape != (p, p):
                raise InvalidArgument("gains.k_pi", f"a ({p}, {p}) matrix", f"shape {k_pi.shape}")
            self._inv_k_pi = np.linalg.inv(k_pi)
        else:
            self._inv_k_pi = 1.0 / positive_diagonal("gains.k_pi", gains.k_pi, p)
        self._k_pi_uniform = not self._k_pi_matrix and bool(np.all(self._inv_k_pi == self._inv_k_pi[0]))
        self._inv_k_h = 1.0 / positive_diagonal("gains.k_h", gains.k_h, r)
        self._k_h_uniform = bool(np.all(self._inv_k_h == self._inv_k_h[0]))

        self._initial_parameters = (
            regressor.true_parameters()
            if initial_parameters is None
            else vector("initial_parameters", initial_parameters, p).copy()
        )
        full_wrench = (
            np.zeros(6) if initial_wrench is None else vector("initial_wrench", initial_wrench, 6)
        )
        self._initial_wrench = full_wrench[self._index_list].copy()
        self._initial_phase = Phase.parse(phase)
        self._phase = self._initial_phase

        # Estimates, each with a spare buffer: a step writes the new estimate into the spare
        # and swaps the two only once the torque is known to be finite.
        self._theta = self._initial_parameters.copy()
        self._theta_next = np.zeros(p)
        self._h = self._initial_wrench.copy()
        self._h_next = np.zeros(r)
        self._d_h = np.zeros(r)
        self._d_theta = np.zeros(p)
        self._gradient = np.zeros(p)
        self._last_dt = 1.0
        # Inverse-dynamics models holding the frozen π̂ (contact and fixed phases), with
        # gravity scaled by the polarisation weights 5/4 and 1/4 (see regressor.py).
        self._id_sum = model.copy()
        self._id_difference = model.copy()
        self._id_sum_data = self._id_sum.createData()
        self._id_difference_data = self._id_difference.createData()
        self._id_stale = True

        # One matrix turns z = [q̃, q̃̇, q̇, q̇_d, q̈_d] into every vector the step needs
        # (one BLAS call instead of a dozen element-wise ones); rows are grouped in blocks
        # of nv, named by the _W_* indices below.
        self._z = np.zeros(5 * nv)
        self._w = np.zeros(_W_BLOCKS * nv)
        self._mix = np.zeros((_W_BLOCKS * nv, 5 * nv))
        blocks = [self._w[i * nv : (i + 1) * nv] for i in range(_W_BLOCKS)]
        (
            self._sigma,
            self._dq_r,
            self._ddq_r,
            self._half_sum,
            self._half_difference,
            self._damping_free,
            self._damping_id,
            self._sigma_wrench,
            self._sigma_parameters,
        ) = blocks
        self._fill_mix(dt=1.0)

        self._tau = np.zeros(nv)
        self._tmp = np.zeros(nv)
        self._zero = np.zeros(nv)
        self._coulomb = np.zeros(nv)
        self._Y = np.zeros((nv, p))
        self._JS = np.zeros((r, nv))

    def _fill_mix(self, dt: float) -> None:
        """(Re)build the linear map from ``z`` to the step's vectors for a period ``dt``."""
        nv = self.nv
        eye, lam, k_d = np.eye(nv), np.diag(self._lam), np.diag(self._k_d)
        e, de, dq, dq_d, ddq_d = (slice(i * nv, (i + 1) * nv) for i in range(5))
        mix = self._mix
        mix[:] = 0.0

        def block(index: int) -> np.ndarray:
            return mix[index * nv : (index + 1) * nv]

        sigma = np.hstack([lam, eye, 0 * eye, 0 * eye, 0 * eye])  # q̃̇ + Λ q̃
        dq_r = np.hstack([lam, 0 * eye, 0 * eye, eye, 0 * eye])  # q̇_d + Λ q̃
        block(_W_SIGMA)[:] = sigma
        block(_W_DQ_R)[:] = dq_r
        block(_W_DDQ_R)[:, de] = lam  # q̈_d + Λ q̃̇
        block(_W_DDQ_R)[:, ddq_d] = eye
        block(_W_HALF_SUM)[:] = 0.5 * dq_r
        block(_W_HALF_SUM)[:, dq] += 0.5 * eye  # (q̇ + q̇_r)/2
        block(_W_HALF_DIFFERENCE)[:] = -0.5 * dq_r
        block(_W_HALF_DIFFERENCE)[:, dq] += 0.5 * eye  # (q̇ − q̇_r)/2
        block(_W_DAMPING_FREE)[:] = k_d @ sigma  # K_D σ
        friction = self._id_sum.damping if self.regressor.viscous_friction else np.zeros(nv)
        block(_W_DAMPING_ID)[:] = k_d @ sigma + np.diag(friction) @ dq_r  # K_D σ + F̂ q̇_r
        self._set_period(dt)
        _ = e, dq_d

    def _set_period(self, dt: float) -> None:
        """Rescale the two ``dt``-dependent blocks of the mixing map (cheap: no rebuild)."""
        nv, mix = self.nv, self._mix
        sigma = mix[_W_SIGMA * nv : (_W_SIGMA + 1) * nv]
        wrench_scale = dt * (self._inv_k_h[0] if self._k_h_uniform else 1.0)
        np.multiply(sigma, wrench_scale, out=mix[_W_SIGMA_WRENCH * nv : (_W_SIGMA_WRENCH + 1) * nv])
        parameter_scale = dt * (self._inv_k_pi[0] if self._k_pi_uniform else 1.0)
        np.multiply(
            sigma, parameter_scale, out=mix[_W_SIGMA_PARAMETERS * nv : (_W_SIGMA_PARAMETERS + 1) * nv]
        )
        self._last_dt = dt

    # ------------------------------------------------------------------ state
    @property
    def phase(self) -> Phase:
        """Current phase; set it with a :class:`Phase` or its string value."""
        return self._phase

    @phase.setter
    def phase(self, value: Phase | str) -> None:
        self._phase = Phase.parse(value)

    @property
    def theta_hat(self) -> FloatArray:
        """Estimated dynamic parameters ``π̂``, shape (n_params,) (a copy)."""
        return self._theta.copy()

    @theta_hat.setter
    def theta_hat(self, value: ArrayLike) -> None:
        self._theta[:] = vector("theta_hat", value, self.n_params)
        self._id_stale = True

    @property
    def h_hat(self) -> FloatArray:
        """Estimated wrench ``ĥ`` on the environment, world-aligned ``[f; m]``, shape (6,),
        zero in the components that are not estimated [N, N m] (a copy)."""
        full = np.zeros(6)
        full[self._index_list] = self._h
        return full

    @h_hat.setter
    def h_hat(self, value: ArrayLike) -> None:
        self._h[:] = vector("h_hat", value, 6)[self._index_list]

    @property
    def h_hat_rate(self) -> FloatArray:
        """``ĥ̇`` during the last step, shape (6,) [N/s] (zero when ``ĥ`` did not adapt)."""
        full = np.zeros(6)
        if self._last_dt > 0 and (self._phase is Phase.FREE or self._phase is Phase.CONTACT):
            full[self._index_list] = self._d_h / self._last_dt
        return full

    @property
    def sigma(self) -> FloatArray:
        """Sliding variable ``σ = q̃̇ + Λ q̃`` of the last step, shape (nv,) [rad/s] (a view)."""
        return self._sigma

    def reset(self) -> None:
        """Return to the initial estimates and phase."""
        self._theta[:] = self._initial_parameters
        self._h[:] = self._initial_wrench
        self._d_h[:] = 0.0
        self._phase = self._initial_phase
        self._id_stale = True

    # ------------------------------------------------------------------ step
    def step(
        self,
        q: FloatArray,
        dq: FloatArray,
        q_d: FloatArray,
        dq_d: FloatArray,
        ddq_d: FloatArray,
        dt: float,
    ) -> FloatArray:
        """One control step: the estimates advance by ``dt``, then the torque (7).

        Args:
            q: Measured configuration, shape (nq,) [rad].
            dq: Measured velocity, shape (nv,) [rad/s].
            q_d: Desired configuration, shape (nq,) [rad].
            dq_d: Desired velocity, shape (nv,) [rad/s].
            ddq_d: Desired acceleration, shape (nv,) [rad/s²].
            dt: Control period [s], > 0.

        Returns:
            Joint torque ``u``, shape (nv,) [N m]; an internal buffer, overwritten by the
            next call.

        Raises:
            InvalidArgument: Wrong shape or type, or ``dt <= 0``.
            NonFiniteValue: An input holds NaN/inf (estimates unchanged).
            NonFiniteTorque: The torque is not finite (estimates unchanged).

        The estimation laws are integrated semi-implicitly: ``π̂`` and ``ĥ`` are updated
        from this step's ``σ`` first and the torque uses the updated values. (Explicit
        Euler, torque first, makes the ``σ``–``π̃`` loop of (7)–(8) a forward-Euler
        oscillator that diverges once ``dt · ‖Y K_π⁻¹ Yᵀ‖ / ‖B‖`` exceeds ``K_D / B``;
        this ordering is its symplectic variant.)
        """
        try:
            valid = (
                (q.shape, dq.shape, q_d.shape, dq_d.shape, ddq_d.shape) == self._input_shapes
                and q.dtype == dq.dtype == q_d.dtype == dq_d.dtype == ddq_d.dtype == _FLOAT64
            )
        except AttributeError:
            valid = False
        if not valid:
            q, dq, q_d, dq_d, ddq_d = self._converted(q, dq, q_d, dq_d, ddq_d)
        if dt != self._last_dt:
            if not (isinstance(dt, float) and 0.0 < dt < math.inf):
                dt = positive_scalar("dt", dt)
            self._set_period(dt)
        phase = self._phase
        uses_regressor = phase is Phase.FREE or phase is Phase.IDENTIFY
        if self._id_stale and not uses_regressor:
            self._refresh_inverse_dynamics()  # π̂ changed: new RNEA models and F̂ in the map

        nv, z = self.nv, self._z
        if self._vector_error:
            np.subtract(q_d, q, out=z[:nv])
        else:
            z[:nv] = pin.difference(self.model, q, q_d)
        np.subtract(dq_d, dq, out=z[nv : 2 * nv])
        z[2 * nv : 3 * nv] = dq
        z[3 * nv : 4 * nv] = dq_d
        z[4 * nv :] = ddq_d
        np.dot(self._mix, z, out=self._w)

        J = pin.computeFrameJacobian(self.model, self.data, q, self._tip, pin.LOCAL_WORLD_ALIGNED)
        JS = (
            J[self._wrench_slice]
            if self._wrench_slice is not None
            else np.take(J, self.wrench_indices, axis=0, out=self._JS)
        )
        adapt_wrench = phase is Phase.FREE or phase is Phase.CONTACT
        h = self._h
        if adapt_wrench:
            d_h, h = self._d_h, self._h_next
            np.dot(JS, self._sigma_wrench, out=d_h)  # dt K_h⁻¹ S J σ
            if not self._k_h_uniform:
                d_h *= self._inv_k_h
            np.add(self._h, d_h, out=h)
        tau = self._tau
        theta = self._theta
        if uses_regressor:
            Y, theta = self._Y, self._theta_next
            self.regressor.evaluate_polarized(
                q, dq, self._dq_r, self._ddq_r, self._half_sum, self._half_difference, Y
            )
            d_theta = self._d_theta
            if self._k_pi_uniform:
                np.dot(self._sigma_parameters, Y, out=d_theta)  # dt K_π⁻¹ Yᵀ σ
            elif self._k_pi_matrix:
                np.dot(self._sigma_parameters, Y, out=self._gradient)
                np.dot(self._inv_k_pi, self._gradient, out=d_theta)
            else:
                np.dot(self._sigma_parameters, Y, out=d_theta)
                d_theta *= self._inv_k_pi
            np.add(self._theta, d_theta, out=theta)
            np.dot(Y, theta, out=tau)
            tau += self._damping_free
        else:
            self._inverse_dynamics(q, dq, tau)
        np.dot(h, JS, out=self._tmp)
        tau += self._tmp
        if not math.isfinite(float(np.dot(tau, tau))):
            self._raise_non_finite(q, dq, q_d, dq_d, ddq_d)

        # Commit (buffer swaps: nothing is copied).
        if theta is not self._theta:
            self._theta, self._theta_next = theta, self._theta
            self._id_stale = True
        if h is not self._h:
            self._h, self._h_next = h, self._h
        return tau

    def _inverse_dynamics(self, q: FloatArray, dq: FloatArray, out: FloatArray) -> None:
        """``Y(q, q̇, q̇_r, q̈_r) π̂ + K_D σ`` by two RNEA passes on models holding ``π̂``.

        ``Y π̂ = rnea_{5/4 g}(q, (q̇+q̇_r)/2, q̈_r) − rnea_{1/4 g}(q, (q̇−q̇_r)/2, 0) + F̂ q̇_r``
        (the regressor's polarisation, eq. 14), ``F̂ q̇_r + K_D σ`` coming from the mixing map.
        """
        np.subtract(
            pin.rnea(self._id_sum, self._id_sum_data, q, self._half_sum, self._ddq_r),
            pin.rnea(
                self._id_difference, self._id_difference_data, q, self._half_difference, self._zero
            ),
            out=out,
        )
        out += self._damping_id
        if self.regressor.coulomb_friction:
            self.regressor.coulomb_sign(dq, out=self._coulomb)
            self._coulomb *= self._id_sum.friction
            out += self._coulomb

    def _refresh_inverse_dynamics(self) -> None:
        reg = self.regressor
        for model, factor in ((self._id_sum, 1.25), (self._id_difference, 0.25)):
            reg.apply_parameters(self._theta, model)
            gravity = model.gravity
            gravity.linear = factor * np.asarray(self.model.gravity.linear)
            model.gravity = gravity
        self._id_stale = False
        self._fill_mix(self._last_dt)

    # ------------------------------------------------------------------ errors
    def _converted(self, *arrays: Any) -> tuple[FloatArray, ...]:
        nq, nv = self.model.nq, self.model.nv
        names = ("q", "dq", "q_d", "dq_d", "ddq_d")
        sizes = (nq, nv, nq, nv, nv)
        return tuple(
            np.ascontiguousarray(vector(n, a, s)) for n, a, s in zip(names, arrays, sizes, strict=True)
        )

    def _raise_non_finite(self, *arrays: FloatArray) -> None:
        for name, array in zip(("q", "dq", "q_d", "dq_d", "ddq_d"), arrays, strict=True):
            if not np.all(np.isfinite(array)):
                raise NonFiniteValue(name, "finite values", f"{array}")
        raise NonFiniteTorque(
            f"tau: the control law gave a non-finite torque {self._tau} from finite inputs "
            f"(theta_hat finite: {bool(np.all(np.isfinite(self._theta)))}); estimates unchanged"
        )


_FLOAT64 = np.dtype(np.float64)

# Blocks of the mixing map's output (see AdaptiveInteractionController._fill_mix).
(
    _W_SIGMA,
    _W_DQ_R,
    _W_DDQ_R,
    _W_HALF_SUM,
    _W_HALF_DIFFERENCE,
    _W_DAMPING_FREE,
    _W_DAMPING_ID,
    _W_SIGMA_WRENCH,
    _W_SIGMA_PARAMETERS,
) = range(9)
_W_BLOCKS = 9

_VECTOR_JOINTS = {
    "JointModelRX",
    "JointModelRY",
    "JointModelRZ",
    "JointModelRevoluteUnaligned",
    "JointModelPX",
    "JointModelPY",
    "JointModelPZ",
    "JointModelPrismaticUnaligned",
}


def adaptation_gain(
    information: FloatArray, rate: float, regularization: float = 1e-4
) -> FloatArray:
    """A matrix ``K_π`` for law (8) under which every excited direction adapts at ``rate``.

    With the information matrix ``M = mean(Yᵀ Y)`` of a planned trajectory (eq. 12,
    :meth:`Regressor.information_matrix`), ``K_π = M / rate`` makes the averaged error
    dynamics ``π̃̇ ≈ −K_π⁻¹ M π̃ / K_D`` isotropic: every excited direction converges at
    ``rate / K_D`` instead of at a speed set by its own, possibly tiny, eigenvalue. The
    matrix is computed in column-normalised coordinates and regularised by
    ``regularization`` (relative to the largest normalised eigenvalue), so directions that
    the trajectory does not excite adapt slowly instead of not at all. Any symmetric
    positive definite ``K_π`` keeps the Lyapunov argument (9)–(10).

    Args:
        information: ``M``, shape (p, p), symmetric positive semi-definite.
        rate: Adaptation speed [same units as ``K_D``], > 0.
        regularization: Relative floor on the normalised eigenvalues, > 0.

    Returns:
        ``K_π``, shape (p, p), symmetric positive definite.
    """
    M = np.asarray(information, dtype=float)
    if M.ndim != 2 or M.shape[0] != M.shape[1] or not np.all(np.isfinite(M)):
        raise InvalidArgument("information", "a finite square matrix", f"shape {M.shape}")
    rate = positive_scalar("rate", rate)
    regularization = positive_scalar("regularization", regularization)
    diagonal = np.diag(M).copy()
    floor = 1e-12 * max(float(diagonal.max()), 1e-300)
    scale = np.sqrt(np.where(diagonal > floor, diagonal, float(diagonal.max()) or 1.0))
    normalised = M / np.outer(scale, scale)
    normalised = 0.5 * (normalised + normalised.T)
    largest = float(np.linalg.eigvalsh(normalised)[-1])
    normalised += regularization * max(largest, 1.0) * np.eye(M.shape[0])
    return np.outer(scale, scale) * normalised / rate
