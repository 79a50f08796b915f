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

from .._validation import FloatArray, positive_diagonal, positive_scalar, vector
from ..dynamics.regressor import Regressor, excited_columns, wrench_indices
from ..errors import InvalidArgument, NonFiniteTorque, NonFiniteValue, NotObservable
from .safeguards import Safeguards

PARAMETRIZATIONS = ("euclidean", "log-cholesky")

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
            (r,); ``ĥ̇ = K_h⁻¹ S J σ``, so ``K_h`` is in [m/N]. Table 3: ``5e-4``.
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
        regressor: The robot's :class:`~adaptive_interaction.dynamics.regressor.Regressor`.
        wrench: Estimated wrench components, names from ``"fx" "fy" "fz" "mx" "my" "mz"``
            (world-aligned, at the tip frame). Default: the robot's (forces, or ``fx, fz``
            for the planar paper arm).
        gains: :class:`Gains`; default Table 3 of the paper.
        initial_parameters: ``π̂(0)``, shape (n_params,); default the URDF's parameters.
        initial_wrench: ``ĥ(0)``, the full 6-vector [N, N m]; default zero. Components that
            are not estimated are ignored.
        phase: Initial phase, ``"free"``, ``"contact"``, ``"fixed"`` or ``"identify"``.
        safeguards: :class:`~adaptive_interaction.control.safeguards.Safeguards` (projection, dead
            zone, leakage, torque saturation); default none, the paper's laws as printed.
        parametrization: How law (8) moves ``π̂``: ``"euclidean"`` (the paper's
            ``π̂̇ = K_π⁻¹ Yᵀ σ``) or ``"log-cholesky"``, physically consistent: each body's
            10 parameters are adapted in log-Cholesky coordinates ``θ`` (Rucker & Wensing
            2022; friction and rotor inertia as ``log``), ``θ̇ = K_θ⁻¹ (∂π/∂θ)ᵀ Yᵀ σ``
            with ``K_θ = J₀ᵀ K_π J₀ + μ I`` (``J₀ = ∂π/∂θ`` at ``π̂(0)``, so both laws start
            with similar rates; the floor ``μ`` bounds the rate of coordinates that barely
            move ``π``), a trust region of 0.05 per coordinate and step, and the estimate
            held on an ``exp`` overflow; ``π̂ = π(θ)`` is a physical rigid body at every step. The
            Lyapunov argument (9)–(10) is not claimed for this law (``V``'s parameter term
            is not quadratic in ``θ``); the parameter box of ``safeguards`` is not applied
            (the map is the constraint), though ``initial_parameters`` must lie in it. Needs
            the full (not base) regressor.

    Switching phase is bumpless: the torque (7) has the same form in every phase and the
    estimates carry over, so only the adaptation changes. Changing ``K_D`` or ``Λ``
    changes the torque itself; :meth:`set_gains` can blend them over a transition time.

    With the Euclidean parametrization (the default, with or without safeguards) the
    library's own code allocates nothing per step (only Pinocchio's bindings return
    fresh arrays; the log-Cholesky map allocates small temporaries, about 25 kB per step on
    the Panda); the torque is returned in an internal buffer that the next step
    overwrites (copy it to keep it).

    Implementation: the step keeps the transposed augmented regressor of (4),
    ``Y_aᵀ = [Yᵀ; S J; (K_D σ)ᵀ]``, and ``π̂_a = [π̂; ĥ; 1]``, so that (7) is one product
    ``u = Y_a π̂_a`` and (8) one product ``Y_aᵀ σ``; all the vectors built from the errors
    (``σ``, ``q̇_r``, ``q̈_r``, the polarisation velocities, ``K_D σ``) come from one
    matrix–vector product with the stacked inputs. This keeps the Python-level work to a
    dozen NumPy calls beside Pinocchio's.
    """

    def __init__(
        self,
        regressor: Regressor,
        wrench: tuple[str, ...] | list[str] | None = None,
        gains: Gains | None = None,
        initial_parameters: ArrayLike | None = None,
        initial_wrench: ArrayLike | None = None,
        phase: Phase | str = Phase.FREE,
        safeguards: Safeguards | None = None,
        parametrization: str = "euclidean",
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

        self._initial_gains = gains
        self._set_adaptation_gains(gains)
        self._k_d = positive_diagonal("gains.k_d", gains.k_d, nv)
        self._lam = positive_diagonal("gains.lam", gains.lam, nv)
        self._blend: tuple[FloatArray, FloatArray, FloatArray, FloatArray, float] | None = None
        self._blend_elapsed = 0.0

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
        self._configure_safeguards(safeguards)
        if parametrization not in PARAMETRIZATIONS:
            raise InvalidArgument(
                "parametrization", f"one of {PARAMETRIZATIONS}", repr(parametrization)
            )
        self.parametrization = parametrization
        self._consistent: Any = None
        if parametrization == "log-cholesky":
            if getattr(regressor, "base", None) is not None:
                raise InvalidArgument(
                    "parametrization",
                    "'euclidean' with a base-parameter regressor (log-Cholesky coordinates "
                    "are per body)",
                    repr(parametrization),
                )
            from ..dynamics.physical import LogCholeskyMap

            self._consistent = LogCholeskyMap(regressor)
            self._box = False
            self._lc_theta = self._consistent.to_coordinates(self._initial_parameters)
            self._lc_initial = self._lc_theta.copy()
            self._lc_theta_next = np.zeros(p)
            self._lc_pullback = np.zeros(p)
            self._lc_step = np.zeros(p)
            self._lc_parameters = np.zeros(p)
            self._lc_abs = np.zeros(p)
            self._lc_finite = np.zeros(p, dtype=bool)
            self._lc_advanced = False
            self._set_consistent_gain()

        # π̂_a and its spare: a step writes the new estimate into the spare and swaps the
        # two only once the torque is known to be finite.
        n_a = p + r + 1
        self._theta_a = np.zeros(n_a)
        self._theta_a_next = np.zeros(n_a)
        self._gradient = np.zeros(n_a)
        self._d_theta_a = np.zeros(n_a)
        self._h_next = np.zeros(r)
        self._d_h = np.zeros(r)
        self._d_h_next = np.zeros(r)
        self._last_dt = 1.0
        self.saturated = False
        # Inverse-dynamics models holding the frozen π̂ (contact and fixed phases), with
        # gravity scaled by the polarisation weights 5/4 and 1/4 (see regressor.py).
        self._id_sum = model.copy()
        self._id_difference = model.copy()
        self._id_sum_data = self._id_sum.createData()
        self._id_difference_data = self._id_difference.createData()

        # Rows [0, n_a) of `_rows` are Y_aᵀ; rows [n_a − 1, n_a − 1 + blocks) are the
        # outputs of the mixing map, whose first block (K_D σ) is Y_aᵀ's last row.
        self._rows = np.zeros((n_a - 1 + _W_BLOCKS, nv))
        self._Y_aT = self._rows[:n_a]
        self._w = self._rows[n_a - 1 :].reshape(-1)
        (
            self._damping_free,
            self._sigma,
            self._dq_r,
            self._ddq_r,
            self._half_sum,
            self._half_difference,
            self._damping_id,
            self._sigma_dt,
            self._sigma_wrench,
        ) = (self._w[i * nv : (i + 1) * nv] for i in range(_W_BLOCKS))
        self._z = np.zeros(5 * nv)
        self._mix = np.zeros((_W_BLOCKS * nv, 5 * nv))
        self._tau = np.zeros(nv)
        self._tmp = np.zeros(nv)
        self._zero = np.zeros(nv)
        self._coulomb = np.zeros(nv)
        self._JS = np.zeros((r, nv))
        self._last_used_regressor = False
        self.reset()

    def _set_adaptation_gains(self, gains: Gains) -> None:
        """Store the gains and build the adaptation gain of (8) on ``π̂_a`` per phase."""
        p, r = self.n_params, len(self.wrench_indices)
        self.gains = gains
        k_pi = np.asarray(gains.k_pi, dtype=float)
        if k_pi.ndim == 2:
            if k_pi.shape != (p, p):
                raise InvalidArgument("gains.k_pi", f"a ({p}, {p}) matrix", f"shape {k_pi.shape}")
            inv_k_pi = np.linalg.inv(k_pi)
        else:
            inv_k_pi = np.diag(1.0 / positive_diagonal("gains.k_pi", gains.k_pi, p))
        inv_k_h = 1.0 / positive_diagonal("gains.k_h", gains.k_h, r)
        self._inv_k_h = inv_k_h
        self._k_h_uniform = bool(np.all(inv_k_h == inv_k_h[0]))
        # Gain of (8) on π̂_a = [π̂; ĥ; 1] per phase: law (8) adapts both blocks, the
        # identification phase only π̂; the constant 1 (it multiplies K_D σ) never moves.
        n_a = p + r + 1
        self._gain_free = np.zeros((n_a, n_a))
        self._gain_free[:p, :p] = inv_k_pi
        self._gain_free[p : p + r, p : p + r] = np.diag(inv_k_h)
        self._gain_identify = self._gain_free.copy()
        self._gain_identify[p : p + r, p : p + r] = 0.0
        diagonal = bool(np.all(inv_k_pi == np.diag(np.diag(inv_k_pi))))
        self._scale_free = np.diag(self._gain_free).copy() if diagonal else None
        self._scale_identify = np.diag(self._gain_identify).copy() if diagonal else None
        if getattr(self, "_consistent", None) is not None:
            self._set_consistent_gain()

    def _set_consistent_gain(self) -> None:
        """``K_θ = J₀ᵀ K_π J₀ + μ I``: the log-Cholesky law's gain (see the class doc).

        ``μ = 1e-3 λ_max(J₀ᵀ K_π J₀)`` bounds the adaptation rate of coordinates that barely
        move ``π`` (a thin link's log-inertia about its axis, where ``J₀``'s column is
        ~0): without it their rate ``∝ 1/‖J₀ e_i‖²`` is enormous and the loop diverges.
        """
        p = self.n_params
        jacobian = self._consistent.jacobian(self._lc_initial)
        inv_k_pi = self._gain_free[:p, :p]
        k_theta = jacobian.T @ np.linalg.solve(inv_k_pi, jacobian)
        k_theta = 0.5 * (k_theta + k_theta.T)
        mu = _LOG_CHOLESKY_FLOOR * float(np.linalg.eigvalsh(k_theta)[-1])
        self._lc_gain = np.linalg.inv(k_theta + mu * np.eye(p))

    # ------------------------------------------------------------------ mixing map
    def _fill_mix(self) -> None:
        """Build the linear map from the stacked inputs ``z`` to the step's vectors.

        ``z = [q_d, q̇_d, q, q̇, q̈_d]`` (or ``[q̃, q̇_d, 0, q̇, q̈_d]`` when ``q̃`` needs
        ``pin.difference``), so that ``q̃ = z₀ − z₂`` and ``q̃̇ = z₁ − z₃``.
        """
        nv = self.nv
        eye, zero = np.eye(nv), np.zeros((nv, nv))
        lam, k_d = np.diag(self._lam), np.diag(self._k_d)
        # In terms of x = [q̃, q̃̇, q̇, q̇_d, q̈_d]:
        sigma = np.hstack([lam, eye, zero, zero, zero])  # q̃̇ + Λ q̃
        dq_r = np.hstack([lam, zero, zero, eye, zero])  # q̇_d + Λ q̃
        ddq_r = np.hstack([zero, lam, zero, zero, eye])  # q̈_d + Λ q̃̇
        dq = np.hstack([zero, zero, eye, zero, zero])
        friction = self._id_sum.damping if self.regressor.viscous_friction else np.zeros(nv)
        wrench_scale = self._last_dt * (self._inv_k_h[0] if self._k_h_uniform else 1.0)
        blocks = {
            _W_DAMPING_FREE: k_d @ sigma,
            _W_SIGMA: sigma,
            _W_DQ_R: dq_r,
            _W_DDQ_R: ddq_r,
            _W_HALF_SUM: 0.5 * (dq + dq_r),
            _W_HALF_DIFFERENCE: 0.5 * (dq - dq_r),
            _W_DAMPING_ID: k_d @ sigma + np.diag(friction) @ dq_r,
            _W_SIGMA_DT: self._last_dt * sigma,
            _W_SIGMA_WRENCH: wrench_scale * sigma,
        }
        # x = T z
        T = np.block(
            [
                [eye, zero, -eye, zero, zero],
                [zero, eye, zero, -eye, zero],
                [zero, zero, zero, eye, zero],
                [zero, eye, zero, zero, zero],
                [zero, zero, zero, zero, eye],
            ]
        )
        for index, block in blocks.items():
            self._mix[index * nv : (index + 1) * nv] = block @ T

    def _set_period(self, dt: float) -> None:
        """Rescale the two ``dt``-dependent blocks of the mixing map in place (no allocation:
        a loop that passes a measured, jittery ``dt`` stays fast)."""
        nv, mix = self.nv, self._mix
        sigma = mix[_W_SIGMA * nv : (_W_SIGMA + 1) * nv]
        np.multiply(sigma, dt, out=mix[_W_SIGMA_DT * nv : (_W_SIGMA_DT + 1) * nv])
        wrench_scale = dt * (self._inv_k_h[0] if self._k_h_uniform else 1.0)
        np.multiply(sigma, wrench_scale, out=mix[_W_SIGMA_WRENCH * nv : (_W_SIGMA_WRENCH + 1) * nv])
        self._last_dt = dt

    def _refresh_inverse_dynamics(self) -> None:
        """Write ``π̂`` into the two RNEA models (and ``F̂`` into the mixing map)."""
        theta = self._theta_a[: self.n_params]
        for model, factor in ((self._id_sum, 1.25), (self._id_difference, 0.25)):
            self.regressor.apply_parameters(theta, model)
            gravity = model.gravity
            gravity.linear = factor * np.asarray(self.model.gravity.linear)
            model.gravity = gravity
        self._id_stale = False
        self._fill_mix()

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
        return self._theta_a[: self.n_params].copy()

    @theta_hat.setter
    def theta_hat(self, value: ArrayLike) -> None:
        theta = vector("theta_hat", value, self.n_params)
        if self._consistent is not None:
            self._lc_theta = self._consistent.to_coordinates(theta)
        self._theta_a[: self.n_params] = theta
        self._id_stale = True

    @property
    def h_hat(self) -> FloatArray:
        """Estimated wrench ``ĥ`` on the environment, world-aligned ``[f; m]``, shape (6,),
        zero in the components that are not estimated [N, N m] (a copy)."""
        full = np.zeros(6)
        full[self._index_list] = self._theta_a[self.n_params : -1]
        return full

    @h_hat.setter
    def h_hat(self, value: ArrayLike) -> None:
        self._theta_a[self.n_params : -1] = vector("h_hat", value, 6)[self._index_list]

    @property
    def h_hat_rate(self) -> FloatArray:
        """``ĥ̇`` during the last step, shape (6,) [N/s] (zero when ``ĥ`` did not adapt)."""
        full = np.zeros(6)
        full[self._index_list] = self._d_h / self._last_dt
        return full

    @property
    def sigma(self) -> FloatArray:
        """Sliding variable ``σ = q̃̇ + Λ q̃`` of the last step, shape (nv,) [rad/s] (a copy)."""
        return self._sigma.copy()

    @property
    def last_regressor_transposed(self) -> FloatArray | None:
        """``Y_aᵀ = [Yᵀ; S J]`` of the last step, shape (n_params + r, nv), or ``None`` if
        the last step did not evaluate the regressor (contact and fixed phases). A view of
        an internal buffer (for monitors: :class:`~adaptive_interaction.estimation.excitation.
        ExcitationMonitor`)."""
        return self._Y_aT[:-1] if self._last_used_regressor else None

    def wrench_jacobian(self, q: ArrayLike) -> FloatArray:
        """``S J(q)``: the rows of the tip Jacobian (world-aligned) of the estimated wrench
        components, shape (r, nv) (a new array)."""
        q = vector("q", q, self.model.nq)
        J = pin.computeFrameJacobian(self.model, self.data, q, self._tip, pin.LOCAL_WORLD_ALIGNED)
        return J[self._index_list]

    def observability(self, q: ArrayLike) -> float:
        """Smallest singular value of ``S J(q)``: how well the estimated wrench components
        are observable at ``q`` (condition (18); zero means some are not) [m or rad]."""
        return float(np.linalg.svd(self.wrench_jacobian(q), compute_uv=False)[-1])

    def check_observability(self, q: ArrayLike, tolerance: float = 1e-6) -> None:
        """Raise :class:`NotObservable` if ``S J(q)`` loses rank (eq. 18).

        A component whose row of ``S J`` is (nearly) a combination of the others produces
        no tracking error the law (15) can see: its estimate would drift. The message names
        the components and the smallest singular value.
        """
        tolerance = positive_scalar("tolerance", tolerance)
        smallest = self.observability(q)
        if smallest < tolerance:
            raise NotObservable(
                f"wrench: the components {list(self.wrench)} are not all observable at this "
                f"configuration (smallest singular value of S J = {smallest:.3g} < "
                f"{tolerance:g}); estimate fewer components, e.g. forces only"
            )

    def set_gains(self, gains: Gains, blend_time: float = 0.0) -> None:
        """Change the gains during a run, keeping the estimates.

        ``K_π`` and ``K_h`` only set adaptation rates and change at once. ``K_D`` and ``Λ``
        enter the torque (7) directly (``K_D σ``, and ``Λ`` through ``σ``, ``q̇_r``,
        ``q̈_r``), so a sudden change is a torque step; with ``blend_time > 0`` they move
        linearly from the old to the new values over that time (bumpless transfer), one
        rebuild of the mixing map per step while blending.

        Args:
            gains: The new :class:`Gains`.
            blend_time: Transition time for ``K_D`` and ``Λ`` [s], >= 0.
        """
        if not isinstance(gains, Gains):
            raise InvalidArgument("gains", "an adaptive_interaction.Gains", type(gains).__name__)
        blend_time = positive_scalar("blend_time", blend_time, allow_zero=True)
        k_d = positive_diagonal("gains.k_d", gains.k_d, self.nv)
        lam = positive_diagonal("gains.lam", gains.lam, self.nv)
        self._set_adaptation_gains(gains)
        if blend_time > 0.0:
            self._blend = (self._k_d.copy(), self._lam.copy(), k_d, lam, blend_time)
            self._blend_elapsed = 0.0
        else:
            self._blend = None
            self._k_d, self._lam = k_d, lam
        self._fill_mix()

    def _advance_blend(self, dt: float) -> None:
        assert self._blend is not None
        k_d0, lam0, k_d1, lam1, duration = self._blend
        self._blend_elapsed += dt
        alpha = min(1.0, self._blend_elapsed / duration)
        self._k_d = (1.0 - alpha) * k_d0 + alpha * k_d1
        self._lam = (1.0 - alpha) * lam0 + alpha * lam1
        if alpha >= 1.0:
            self._blend = None
        self._fill_mix()

    def _configure_safeguards(self, safeguards: Safeguards | None) -> None:
        if safeguards is not None and not isinstance(safeguards, Safeguards):
            raise InvalidArgument(
                "safeguards", "an adaptive_interaction.Safeguards", type(safeguards).__name__
            )
        self.safeguards = Safeguards() if safeguards is None else safeguards
        guard = self.safeguards
        self._guarded = guard.active
        p, nv = self.n_params, self.nv

        def bounds(name: str, value: ArrayLike | None, size: int, fill: float) -> FloatArray:
            if value is None:
                return np.full(size, fill)
            array = np.asarray(value, dtype=float)
            if array.ndim == 0:
                return np.full(size, float(array))
            if array.shape != (size,):
                raise InvalidArgument(
                    f"safeguards.{name}", f"a scalar or shape ({size},)", f"shape {array.shape}"
                )
            return array.copy()

        self._lower = bounds("parameter_lower", guard.parameter_lower, p, -math.inf)
        self._upper = bounds("parameter_upper", guard.parameter_upper, p, math.inf)
        self._box = guard.parameter_lower is not None or guard.parameter_upper is not None
        self._torque_limit = (
            None
            if guard.torque_limit is None
            else bounds("torque_limit", guard.torque_limit, nv, math.inf)
        )
        self._initial_estimates = np.concatenate((self._initial_parameters, self._initial_wrench))
        self._dead_zone, self._leakage = guard.dead_zone, guard.leakage
        self._leak_buffer = np.zeros(p + len(self.wrench_indices))
        self._abs_tau = np.zeros(nv)
        self._exceeded = np.zeros(nv, dtype=bool)
        # The balls of ĥ: (rows, bound), rows as a slice when contiguous (a view, no copy).
        balls: list[tuple[slice | list[int], float]] = []
        for prefix, bound in (("f", guard.max_force), ("m", guard.max_moment)):
            rows = [i for i, name in enumerate(self.wrench) if name.startswith(prefix)]
            if bound is not None and rows:
                contiguous = rows == list(range(rows[0], rows[0] + len(rows)))
                balls.append((slice(rows[0], rows[-1] + 1) if contiguous else rows, bound))
        self._wrench_balls = balls
        outside = (self._initial_parameters < self._lower) | (
            self._initial_parameters > self._upper
        )
        if np.any(outside):
            names = [self.regressor.parameter_names[i] for i in np.flatnonzero(outside)]
            raise InvalidArgument(
                "initial_parameters", "values within the safeguards' bounds", f"{names} outside"
            )

    def _guard_step(self, current: FloatArray, step: FloatArray, start: int, stop: int) -> None:
        """Dead zone and leakage on an estimate increment, in place.

        ``current`` is ``π̂_a[start:stop]`` and ``step`` its increment over this step.
        """
        if self._dead_zone > 0.0:
            sigma = self._sigma
            if math.sqrt(float(np.dot(sigma, sigma))) < self._dead_zone:
                step[:] = 0.0
                return
        if self._leakage > 0.0:
            buffer = self._leak_buffer[: stop - start]
            np.subtract(current, self._initial_estimates[start:stop], out=buffer)
            buffer *= self._leakage * self._last_dt
            step -= buffer

    def _project(self, estimate: FloatArray, start: int, stop: int) -> None:
        """Project ``π̂_a[start:stop]`` (given as ``estimate``) onto the bounds, in place."""
        p = self.n_params
        if self._box and start < p:
            end = min(stop, p) - start
            box = estimate[:end]  # two ufuncs: np.clip's Python wrapper costs 3 µs more
            np.maximum(box, self._lower[start : start + end], out=box)
            np.minimum(box, self._upper[start : start + end], out=box)
        if stop > p:
            wrench = estimate[p - start :]
            for rows, bound in self._wrench_balls:
                part = wrench[rows]
                norm = math.sqrt(float(np.dot(part, part)))
                if norm > bound:
                    wrench[rows] = part * (bound / norm)

    def _exceeds_limit(self, tau: FloatArray) -> bool:
        """Whether ``tau`` exceeds the torque limit (sets :attr:`saturated`)."""
        limit = self._torque_limit
        if limit is None:
            self.saturated = False
        else:
            np.abs(tau, out=self._abs_tau)
            self.saturated = bool(np.any(np.greater(self._abs_tau, limit, out=self._exceeded)))
        return self.saturated

    def reset(self) -> None:
        """Return to the initial estimates, gains and phase."""
        if self.gains is not self._initial_gains or self._blend is not None:
            self.set_gains(self._initial_gains)
        self.saturated = False
        p = self.n_params
        self._theta_a[:p] = self._initial_parameters
        if self._consistent is not None:
            self._lc_theta = self._lc_initial.copy()
        self._theta_a[p:-1] = self._initial_wrench
        self._theta_a[-1] = 1.0
        self._theta_a_next[-1] = 1.0
        self._d_h[:] = 0.0
        self._phase = self._initial_phase
        self._refresh_inverse_dynamics()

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
        phase = self._phase
        regressor_path = phase is Phase.FREE or phase is Phase.IDENTIFY
        if self._blend is not None:
            self._advance_blend(positive_scalar("dt", dt))
        if type(dt) is not float or dt != self._last_dt or (self._id_stale and not regressor_path):
            if not (isinstance(dt, float) and 0.0 < dt < math.inf):
                dt = positive_scalar("dt", dt)
            if self._id_stale and not regressor_path:
                self._last_dt = dt
                self._refresh_inverse_dynamics()  # π̂ changed: new RNEA models and F̂
            else:
                self._set_period(dt)

        z = self._z
        if self._vector_error:
            np.concatenate((q_d, dq_d, q, dq, ddq_d), out=z)
        else:
            nv = self.nv
            z[:nv] = pin.difference(self.model, q, q_d)
            z[nv : 2 * nv] = dq_d
            z[3 * nv : 4 * nv] = dq
            z[4 * nv :] = ddq_d
        np.dot(self._mix, z, out=self._w)
        J = pin.computeFrameJacobian(self.model, self.data, q, self._tip, pin.LOCAL_WORLD_ALIGNED)
        JS = (
            J[self._wrench_slice]
            if self._wrench_slice is not None
            else np.take(J, self.wrench_indices, axis=0, out=self._JS)
        )
        tau = self._tau
        if regressor_path:
            p = self.n_params
            Y_aT = self._Y_aT
            self.regressor.evaluate_polarized(
                q,
                dq,
                self._dq_r,
                self._ddq_r,
                self._half_sum,
                self._half_difference,
                Y_aT[:p],
                transposed=True,
            )
            Y_aT[p:-1] = JS
            gradient, theta_a = self._gradient, self._theta_a_next
            np.dot(Y_aT, self._sigma_dt, out=gradient)  # dt Y_aᵀ σ
            scale = self._scale_free if phase is Phase.FREE else self._scale_identify
            if scale is not None:
                np.multiply(gradient, scale, out=self._d_theta_a)
            else:
                gain = self._gain_free if phase is Phase.FREE else self._gain_identify
                np.dot(gain, gradient, out=self._d_theta_a)
            start = 0
            if self._consistent is not None:
                self._consistent_step(gradient[:p])
                start = p
            if self._guarded:
                stop = p + len(self.wrench_indices) if phase is Phase.FREE else p
                if stop > start:
                    self._guard_step(
                        self._theta_a[start:stop], self._d_theta_a[start:stop], start, stop
                    )
                np.add(self._theta_a, self._d_theta_a, out=theta_a)
                if stop > start:
                    self._project(theta_a[start:stop], start, stop)
                np.subtract(theta_a, self._theta_a, out=self._d_theta_a)
            else:
                np.add(self._theta_a, self._d_theta_a, out=theta_a)
            if self._consistent is not None:
                theta_a[:p] = self._lc_parameters  # exactly π(θ), not π̂ + (π(θ) − π̂)
            np.dot(theta_a, Y_aT, out=tau)  # Y_a π̂_a + K_D σ, eq. (7)
            if self._torque_limit is not None and self._exceeds_limit(tau):
                # Saturated: the torque of (7) is not applied, so adaptation pauses.
                theta_a[:] = self._theta_a
                self._d_theta_a[:] = 0.0
                self._lc_advanced = False
                np.dot(theta_a, Y_aT, out=tau)
                np.clip(tau, -self._torque_limit, self._torque_limit, out=tau)
        else:
            h = self._theta_a[self.n_params : -1]
            if phase is Phase.CONTACT:
                d_h = self._d_h_next
                np.dot(JS, self._sigma_wrench, out=d_h)  # dt K_h⁻¹ S J σ, eq. (15)
                if not self._k_h_uniform:
                    d_h *= self._inv_k_h
                if self._guarded:
                    p = self.n_params
                    stop = p + len(self.wrench_indices)
                    self._guard_step(h, d_h, p, stop)
                    h = np.add(h, d_h, out=self._h_next)
                    self._project(h, p, stop)
                    np.subtract(h, self._theta_a[p:-1], out=d_h)
                else:
                    h = np.add(h, d_h, out=self._h_next)
            self._inverse_dynamics(q, dq, tau)
            np.dot(h, JS, out=self._tmp)
            tau += self._tmp
            if self._torque_limit is not None and self._exceeds_limit(tau):
                if phase is Phase.CONTACT:  # adaptation pauses: back to the held ĥ
                    self._d_h_next[:] = 0.0
                    h_held = self._theta_a[self.n_params : -1]
                    np.subtract(h_held, self._h_next, out=self._h_next)
                    np.dot(self._h_next, JS, out=self._tmp)
                    tau += self._tmp
                    self._h_next[:] = h_held
                np.clip(tau, -self._torque_limit, self._torque_limit, out=tau)
        if not math.isfinite(float(np.dot(tau, tau))):
            self._raise_non_finite(q, dq, q_d, dq_d, ddq_d)

        # Commit.
        self._last_used_regressor = regressor_path
        if regressor_path:
            self._theta_a, self._theta_a_next = self._theta_a_next, self._theta_a
            if self._consistent is not None and self._lc_advanced:
                self._lc_theta, self._lc_theta_next = self._lc_theta_next, self._lc_theta
            self._d_h[:] = self._d_theta_a[self.n_params : -1]
            self._id_stale = True
        elif phase is Phase.CONTACT:
            self._theta_a[self.n_params : -1] = self._h_next
            self._d_h, self._d_h_next = self._d_h_next, self._d_h
        else:
            self._d_h[:] = 0.0
        return tau

    def _consistent_step(self, gradient: FloatArray) -> None:
        """Law (8) in log-Cholesky coordinates: ``θ⁺ = θ + K_θ⁻¹ (∂π/∂θ)ᵀ g`` with
        ``g = dt Yᵀ σ``, then ``π(θ⁺)`` into the spare buffer and its increment into
        ``_d_theta_a[:p]`` (dead zone and leakage act on ``θ``; the step is bounded by
        ``_LOG_CHOLESKY_TRUST`` per coordinate)."""
        p, guard = self.n_params, self.safeguards
        self._consistent.write_pullback(self._lc_theta, gradient, self._lc_pullback)
        step = self._lc_step
        np.dot(self._lc_gain, self._lc_pullback, out=step)
        if self._guarded:
            if guard.dead_zone > 0.0 and float(np.linalg.norm(self._sigma)) < guard.dead_zone:
                step[:] = 0.0
            elif guard.leakage > 0.0:
                step -= (guard.leakage * self._last_dt) * (self._lc_theta - self._lc_initial)
        largest = float(np.abs(step, out=self._lc_abs).max())
        if largest > _LOG_CHOLESKY_TRUST:  # a trust region on the log coordinates
            step *= _LOG_CHOLESKY_TRUST / largest
        np.add(self._lc_theta, step, out=self._lc_theta_next)
        self._consistent.write_parameters(self._lc_theta_next, self._lc_parameters)
        if not np.isfinite(self._lc_parameters, out=self._lc_finite).all():  # exp overflow
            self._lc_parameters[:] = self._theta_a[:p]
            self._lc_theta_next[:] = self._lc_theta
        np.subtract(self._lc_parameters, self._theta_a[:p], out=self._d_theta_a[:p])
        self._lc_advanced = True

    def _inverse_dynamics(self, q: FloatArray, dq: FloatArray, out: FloatArray) -> None:
        """``Y(q, q̇, q̇_r, q̈_r) π̂ + K_D σ`` by two RNEA passes on models holding ``π̂``.

        ``Y π̂ = rnea_{5/4 g}(q, (q̇+q̇_r)/2, q̈_r) − rnea_{1/4 g}(q, (q̇−q̇_r)/2, 0) + F̂ q̇_r``
        (the regressor's polarisation, eq. 14); ``F̂ q̇_r + K_D σ`` comes from the mixing map.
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

    # ------------------------------------------------------------------ errors
    def _converted(self, *arrays: Any) -> tuple[FloatArray, ...]:
        nq, nv = self.model.nq, self.model.nv
        names = ("q", "dq", "q_d", "dq_d", "ddq_d")
        sizes = (nq, nv, nq, nv, nv)
        return tuple(
            np.ascontiguousarray(vector(n, a, s))
            for n, a, s in zip(names, arrays, sizes, strict=True)
        )

    def _raise_non_finite(self, *arrays: FloatArray) -> None:
        for name, array in zip(("q", "dq", "q_d", "dq_d", "ddq_d"), arrays, strict=True):
            if not np.all(np.isfinite(array)):
                raise NonFiniteValue(name, "finite values", f"{array}")
        theta_finite = bool(np.all(np.isfinite(self._theta_a)))
        raise NonFiniteTorque(
            f"tau: the control law gave a non-finite torque {self._tau} from finite inputs "
            f"(estimates finite: {theta_finite}); estimates unchanged"
        )


_FLOAT64 = np.dtype(np.float64)
#: Largest change of a log-Cholesky coordinate per step. The coordinates are logarithms
#: (``θ = log √m``, ``log`` of the Cholesky diagonal), so 0.05 is a 5 % change of a mass or
#: a principal length per step. Near-degenerate bodies of a URDF (a rod's zero inertia
#: about its axis) have coordinates at −10 or below, where a Euclidean-sized step in ``π``
#: is an enormous step in ``θ`` (``J₀⁻¹`` is huge there); without the bound one such step
#: overflows ``exp``.
_LOG_CHOLESKY_TRUST = 0.05
#: Relative floor ``μ`` of the log-Cholesky gain (see ``_set_consistent_gain``). 1e-4 let
#: the xArm7's and Kinova's identification diverge within 0.3 s; 1e-3 and 1e-2 both ran.
_LOG_CHOLESKY_FLOOR = 1e-3

# Blocks of the mixing map's output (see AdaptiveInteractionController._fill_mix). The
# first one must stay first: it doubles as the last row of Y_aᵀ.
(
    _W_DAMPING_FREE,
    _W_SIGMA,
    _W_DQ_R,
    _W_DDQ_R,
    _W_HALF_SUM,
    _W_HALF_DIFFERENCE,
    _W_DAMPING_ID,
    _W_SIGMA_DT,
    _W_SIGMA_WRENCH,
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
    if not np.allclose(M, M.T, rtol=1e-9, atol=1e-12 * float(np.max(np.abs(M)) or 1.0)):
        raise InvalidArgument("information", "a symmetric matrix", "an asymmetric one")
    diagonal = np.diag(M).copy()
    if np.any(diagonal < 0):
        raise InvalidArgument("information", "a positive semi-definite matrix", "negative diagonal")
    scale, _ = excited_columns(M)
    normalised = M / np.outer(scale, scale)
    normalised = 0.5 * (normalised + normalised.T)
    largest = float(np.linalg.eigvalsh(normalised)[-1])
    normalised += regularization * max(largest, 1.0) * np.eye(M.shape[0])
    return np.outer(scale, scale) * normalised / rate
