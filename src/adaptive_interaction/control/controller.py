"""The adaptive interaction controller: control law (7) with estimation laws (8) and (15).

With tracking errors ``q̃ = q_d − q``, ``σ = q̃̇ + Λ q̃``, ``q̇_r = q̇_d + Λ q̃``,
``q̈_r = q̈_d + Λ q̃̇``, the torque is (eq. 7)::

    u = Y(q, q̇, q̇_r, q̈_r) π̂ + Jᵀ Sᵀ ĥ + K_D σ  =  Y_a π̂_a + K_D σ

and the estimates move, depending on the phase (:class:`~.phase.Phase`), by

* ``free`` (eq. 8): ``π̂̇ = K_π⁻¹ Yᵀ σ`` and ``ĥ̇ = K_h⁻¹ S J σ`` (all of ``π̂_a`` adapts);
* ``contact`` (eqs. 14–15): ``π̂`` frozen, ``ĥ̇ = K_h⁻¹ S J σ``; with ``π̂`` frozen,
  ``Y π̂`` is an inverse-dynamics evaluation (:mod:`.frozen_dynamics`);
* ``fixed``: nothing adapts;
* ``identify``: ``π̂̇ = K_π⁻¹ Yᵀ σ`` with ``ĥ`` held (law (8) without the wrench rows, for
  free motion where ``h = 0`` is known).

``J`` is the tip frame's world-aligned Jacobian and ``S`` selects the estimated wrench
components, so ``ĥ`` is the wrench the robot exerts on the environment at the tip, in
world-aligned axes, ``[f; m]`` [N; N m]. Along closed-loop solutions on the exact model,
``V`` of (9) / (16) decreases as ``V̇ = −σᵀ (K_D + F) σ`` (eq. 10).

A step, top to bottom: the mixing map (:mod:`.mixing`) builds every error vector in one
product, the tip Jacobian gives ``S J``, the phase's law (:mod:`.phase_laws`) proposes the
estimates and writes the torque, and the proposal is committed once the torque is finite.
Everything a step touches lives in one set of buffers (:mod:`.step_buffers`): the
transposed augmented regressor of (4), ``Y_aᵀ = [Yᵀ; S J; (K_D σ)ᵀ]``, and
``π̂_a = [π̂; ĥ; 1]``, so that (7) is one product ``u = Y_a π̂_a`` and (8) one product
``Y_aᵀ σ``. The safeguards are a list of limits (:mod:`.limits`) that the laws apply.

With the Euclidean parametrization the library's own code allocates nothing per step
(only Pinocchio's bindings return fresh arrays; the log-Cholesky map allocates small
temporaries, about 25 kB per step on the Panda); the torque is returned in an internal
buffer that a later step overwrites (copy it to keep it); a step that fails leaves the
torque it returned last untouched, so a loop may send it again.

The estimation laws are integrated semi-implicitly: ``π̂`` and ``ĥ`` are updated from
the step's ``σ`` first and the torque uses the updated values. (Explicit Euler, torque
first, makes the ``σ``–``π̃`` loop of (7)–(8) a forward-Euler oscillator that diverges once
``dt · ‖Y K_π⁻¹ Yᵀ‖ / ‖B‖`` exceeds ``K_D / B``; this ordering is its symplectic variant.)
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._not_copyable import ViewsNotCopied
from .._validation import FloatArray, SetOnce, check_type, positive_scalar, vector
from ..dynamics.regressor import Regressor
from ..dynamics.wrench import WrenchJacobian, WrenchSelection
from ..errors import InvalidArgument, NonFiniteTorque
from .frozen_dynamics import FrozenParameterDynamics
from .gains import MAX_SLOPE_STEP, Gains
from .laws import LogCholeskyLaw
from .mixing import INPUTS, check_finite
from .phase import Phase
from .phase_laws import PhaseLaw, phase_laws
from .safeguards import Safeguards, limits_of
from .step_buffers import StepBuffers
from .step_period import StepPeriod

PARAMETRIZATIONS = ("euclidean", "log-cholesky")
__all__ = ["MAX_SLOPE_STEP", "PARAMETRIZATIONS", "AdaptiveInteractionController"]
_FLOAT64 = np.dtype(np.float64)


class AdaptiveInteractionController(ViewsNotCopied):
    """Slotine–Li adaptive controller with contact-wrench estimation (eqs. 7, 8, 14, 15).

    Args:
        regressor: The robot's :class:`~adaptive_interaction.dynamics.regressor.Regressor`.
        wrench: Estimated wrench components, names from ``"fx" "fy" "fz" "mx" "my" "mz"``
            (world-aligned, at the tip frame). Default: the robot's (forces, or ``fx, fz``
            for the planar paper arm).
        gains: :class:`~.gains.Gains`; default :meth:`~.gains.Gains.for_robot` (the
            paper's Table 3 is :meth:`~.gains.Gains.paper`).
        initial_parameters: ``π̂(0)``, shape (n_params,); default the URDF's parameters.
        initial_wrench: ``ĥ(0)``, the full 6-vector [N, N m]; default zero. Components that
            are not estimated are ignored.
        phase: Initial phase, ``"free"``, ``"contact"``, ``"fixed"`` or ``"identify"``.
        safeguards: :class:`~.safeguards.Safeguards` (projection, dead zone, leakage,
            torque saturation); default none, the paper's laws as printed.
        parametrization: How law (8) moves ``π̂``: ``"euclidean"`` (``π̂̇ = K_π⁻¹ Yᵀ σ``)
            or ``"log-cholesky"`` (:class:`~.laws.LogCholeskyLaw`, physical; not boxed by
            ``safeguards``, ``initial_parameters`` in the box; the full regressor).
        relinearization: The log-Cholesky law's (``None``: ``K_θ`` fixed at ``π̂(0)``).

    Switching phase is bumpless (the torque (7) has one form in every phase, the estimates
    carry over); :meth:`set_gains` blends ``K_D`` and ``Λ``. The module docstring: layout.
    """

    wrench, safeguards, parametrization, regressor, robot, nv = (SetOnce() for _ in range(6))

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
        relinearization: float | None = None,
    ) -> None:
        _check_arguments(regressor, gains, safeguards, parametrization)
        self.regressor, self.robot = regressor, regressor.robot
        model = regressor.model
        self.model = model
        nv, p = model.nv, regressor.n_params
        self.nv, self.n_params = nv, p
        self._selection = WrenchSelection(self.robot.wrench if wrench is None else wrench)
        self._selection.check_count(nv)  # S J (r, nv) can have rank r only if r <= nv
        if gains is None:  # scaled to the robot for the estimated components
            gains = Gains.for_robot(self.robot, wrench=self._selection.names)
        self.wrench, self.wrench_indices = self._selection.names, self._selection.indices
        self._jacobian = WrenchJacobian(model, self.robot.tip_frame_id, self._selection)
        r = len(self.wrench_indices)
        self._input_shapes = ((model.nq,), (nv,), (model.nq,), (nv,), (nv,))
        # The gains are checked first (StepPeriod), before the estimates' arguments.
        self._buffers = StepBuffers(model, p, r)
        self._estimate, self._mixing = self._buffers.estimate, self._buffers.mixing
        self._frozen = FrozenParameterDynamics(regressor)
        self._period = StepPeriod(gains, self.robot, self._estimate, self._mixing, self._frozen)
        self._initial_parameters = _initial_parameters(regressor, initial_parameters)
        initial_wrench = np.zeros(6) if initial_wrench is None else initial_wrench
        self._initial_wrench = self._selection.part("initial_wrench", initial_wrench, False)
        self._initial_phase = Phase.parse(phase)
        self.safeguards = Safeguards() if safeguards is None else safeguards
        initial = np.concatenate((self._initial_parameters, self._initial_wrench))
        names = regressor.parameter_names
        self._limits = limits_of(self.safeguards, names, self.wrench, nv, initial)
        self.parametrization = parametrization
        inverse_gain = self._period.gain.inverse_parameter_gain
        self._consistent = (
            LogCholeskyLaw(regressor, self._initial_parameters, inverse_gain, relinearization)
            if parametrization == "log-cholesky"
            else None
        )
        self._last_used_regressor = False
        self._last_JS = np.zeros((r, nv))
        self._build_laws()
        self.reset()

    def _build_laws(self) -> None:
        """The law of every phase, for the gains in force."""
        parts = self._frozen, self._period.gain, self._consistent, self._limits
        self._laws: dict[Phase, PhaseLaw] = phase_laws(self._buffers, self.regressor, *parts)

    @property
    def saturated(self) -> bool:
        """Whether the last step hit the torque limit of the safeguards."""
        return self._limits.saturated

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
            Joint torque ``u``, shape (nv,) [N m]; an internal buffer that a later call
            overwrites (copy it to keep it); a call that fails leaves it as it was.

        Raises:
            InvalidArgument: Wrong shape or type, or ``dt <= 0``.
            NonFiniteValue: An input holds NaN/inf (estimates unchanged).
            NonFiniteTorque: The torque is not finite (estimates unchanged).

        The laws are integrated semi-implicitly (see the module docstring).
        """
        try:
            valid = (
                (q.shape, dq.shape, q_d.shape, dq_d.shape, ddq_d.shape) == self._input_shapes
                and q.dtype == dq.dtype == q_d.dtype == dq_d.dtype == ddq_d.dtype == _FLOAT64
            )
        except AttributeError:
            valid = False
        if not valid:
            q, dq, q_d, dq_d, ddq_d = _converted(self.model, q, dq, q_d, dq_d, ddq_d)
        law, period = self._phase_law, self._period
        period.prepare(dt, law.uses_regressor, (q, dq, q_d, dq_d, ddq_d))
        buffers = self._buffers
        tau = buffers.tau
        try:  # (apply names a NaN or inf input before any NumPy warning)
            buffers.mixing.apply(q, dq, q_d, dq_d, ddq_d)
            JS = self._jacobian.write(q, buffers.JS)  # S J
            law.run(q, dq, JS, period.dt)  # the phase's law: (8), identify, (15), fixed
            finite = math.isfinite(float(tau.dot(tau)))
        except RuntimeWarning:  # an overflow, with NumPy's warnings raised as errors (-W error)
            tau[:] = math.nan  # not computed
            finite = False
        if not finite:
            _raise_non_finite(tau, buffers.estimate.current, q, dq, q_d, dq_d, ddq_d)
        law.commit()  # only after a finite torque: a failed step changes no estimate
        self._last_used_regressor, period.committed_dt = law.uses_regressor, period.dt
        self._last_JS = buffers.keep_wrench_jacobian(JS)
        return buffers.return_torque()

    def set_gains(self, gains: Gains, blend_time: float = 0.0) -> None:
        """Change the gains during a run, keeping the estimates.

        ``K_π`` and ``K_h`` change at once; ``K_D`` and ``Λ`` (which enter the torque (7)
        directly) move linearly to the new values over ``blend_time`` [s] (>= 0, 0: at
        once): a bumpless transfer, one rebuild of the mixing map per step while blending.
        """
        check_type("gains", gains, Gains)
        gain = self._period.set_gains(gains, blend_time)  # (Λ dt is checked again)
        if self._consistent is not None:
            self._consistent.set_gain(gain.inverse_parameter_gain)
        self._build_laws()
        self._phase_law = self._laws[self._phase]

    @property
    def gains(self) -> Gains:
        """The gains in force."""
        return self._period.schedule.gains

    def reset(self) -> None:
        """Return to the initial estimates, gains and phase."""
        schedule = self._period.schedule
        if schedule.changed:
            self.set_gains(schedule.initial)
        self._limits.saturated = False
        self._estimate.reset(self._initial_parameters, self._initial_wrench)
        if self._consistent is not None:
            self._consistent.reset()
        self.phase, self._last_used_regressor = self._initial_phase, False
        self._mixing.sigma[:] = 0.0  # (no last step)
        self._period.refresh_inverse_dynamics()

    @property
    def phase(self) -> Phase:
        """Current phase; set it with a :class:`~.phase.Phase` or its string value."""
        return self._phase

    @phase.setter
    def phase(self, value: Phase | str) -> None:
        self._phase = Phase.parse(value)
        self._phase_law = self._laws[self._phase]

    @property
    def theta_hat(self) -> FloatArray:
        """Estimated dynamic parameters ``π̂``, shape (n_params,) (a copy). Set, it must lie
        in the safeguards' box; leakage still decays toward the constructor's ``π̂(0)``
        (pass ``initial_parameters`` to move that reference)."""
        return self._estimate.parameters.copy()

    @theta_hat.setter
    def theta_hat(self, value: ArrayLike) -> None:
        theta = vector("theta_hat", value, self.n_params)
        self._limits.check_inside("theta_hat", theta)
        if self._consistent is not None:
            self._consistent.set_parameters(theta)
        self._estimate.parameters[:] = theta
        self._frozen.stale = True

    @property
    def h_hat(self) -> FloatArray:
        """Estimated wrench ``ĥ`` on the environment, world-aligned ``[f; m]``, shape (6,),
        zero in the components that are not estimated [N, N m] (a copy). Set, it must lie
        in the safeguards' force and moment balls."""
        return self._selection.expand(self._estimate.wrench)

    @h_hat.setter
    def h_hat(self, value: ArrayLike) -> None:
        wrench = self._selection.part("h_hat", value, others_zero=True)
        self._limits.check_wrench_inside("h_hat", wrench)
        self._estimate.wrench[:] = wrench

    @property
    def h_hat_rate(self) -> FloatArray:
        """``ĥ̇`` during the last step, shape (6,) [N/s] (zero when ``ĥ`` did not adapt)."""
        return self._selection.expand(self._estimate.wrench_increment / self._period.committed_dt)

    @property
    def sigma(self) -> FloatArray:
        """Sliding variable ``σ = q̃̇ + Λ q̃`` of the last step (nv,) [rad/s], a copy."""
        return self._mixing.sigma.copy()

    @property
    def last_regressor_transposed(self) -> FloatArray | None:
        """``Y_aᵀ`` (n_params + r, nv) of the last step, a view; ``None`` in contact, fixed."""
        return self._buffers.Y_aT[:-1] if self._last_used_regressor else None

    @property
    def last_wrench_jacobian(self) -> FloatArray:
        """``S J`` (r, nv) at the ``q`` of the last step that succeeded (zeros before the
        first): :meth:`wrench_jacobian` there, a view that a later step overwrites."""
        return self._last_JS

    def wrench_jacobian(self, q: ArrayLike) -> FloatArray:
        """``S J(q)``: the estimated components' rows of the world-aligned tip Jacobian (r, nv)."""
        return self._jacobian(q)

    def observability(self, q: ArrayLike) -> float:
        """Smallest singular value of ``S J(q)`` (pointwise rank behind (18); 0: unobservable)."""
        return self._jacobian.observability(q)

    def check_observability(self, q: ArrayLike, tolerance: float = 1e-6) -> None:
        """Raise ``NotObservable`` naming the components if ``S J(q)`` loses rank (eq. 18)."""
        self._jacobian.check_observability(q, positive_scalar("tolerance", tolerance))


def _converted(model: pin.Model, *arrays: ArrayLike) -> tuple[FloatArray, ...]:
    """The step's inputs as contiguous float vectors of the right sizes (or a typed error)."""
    sizes = (model.nq, model.nv, model.nq, model.nv, model.nv)
    return tuple(
        np.ascontiguousarray(vector(n, a, s)) for n, a, s in zip(INPUTS, arrays, sizes, strict=True)
    )


def _raise_non_finite(tau: FloatArray, estimate: FloatArray, *arrays: FloatArray) -> None:
    """Name the non-finite input, or report a non-finite torque from finite inputs (or one
    so large that its sum of squares overflows)."""
    check_finite(arrays)
    what = "an overflowing" if np.all(np.isfinite(tau)) else "a non-finite"
    raise NonFiniteTorque(
        f"tau: the control law gave {what} torque {tau} from finite inputs "
        f"(estimates finite: {bool(np.all(np.isfinite(estimate)))}); estimates unchanged"
    )


def _check_arguments(
    regressor: object, gains: object, safeguards: object, parametrization: object
) -> None:
    check_type("regressor", regressor, Regressor)
    if gains is not None:
        check_type("gains", gains, Gains)
    if safeguards is not None:
        check_type("safeguards", safeguards, Safeguards)
    if parametrization not in PARAMETRIZATIONS:
        raise InvalidArgument(
            "parametrization", f"one of {PARAMETRIZATIONS}", repr(parametrization)
        )


def _initial_parameters(regressor: Regressor, value: ArrayLike | None) -> FloatArray:
    """``π̂(0)``: ``value`` (a copy), or the URDF's parameters."""
    if value is None:
        return regressor.true_parameters()
    return vector("initial_parameters", value, regressor.n_params).copy()
