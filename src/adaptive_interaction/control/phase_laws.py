"""The law of each phase: how one step moves ``π̂_a = [π̂; ĥ; 1]`` and gives the torque (7).

* ``free``, law (8): ``Δπ̂_a = K_πa⁻¹ dt Y_aᵀ σ``; the torque is one product ``Y_a π̂_a⁺``.
* ``identify``: law (8) with ``ĥ`` held (``h = 0`` is known in free motion); ``Y_a π̂_a⁺``.
* ``contact``, law (15): ``Δĥ = K_h⁻¹ dt S J σ`` with ``π̂`` frozen (14), so ``Y π̂`` is
  inverse dynamics (RNEA) and the torque ``Y π̂ + Jᵀ Sᵀ ĥ⁺ + K_D σ``.
* ``fixed``: nothing adapts; the torque as in contact.

Each law has the same interface (:class:`PhaseLaw`): :meth:`run` writes the proposal into
the step's buffers (:class:`~.step_buffers.StepBuffers`) and the torque into their ``tau``;
:meth:`commit` makes the proposal current once the torque is known to be finite. The
limits (:mod:`.limits`) restrain the increment, project the proposal and clip the torque;
on a step where the torque exceeds its limit the torque of (7) is not the one applied, so
the proposal is rolled back to the held estimate before the torque is clipped.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from .._validation import FloatArray
from ..dynamics.regressor import Regressor
from .frozen_dynamics import FrozenParameterDynamics
from .laws import EuclideanLaw, LogCholeskyLaw
from .limits import Limits
from .phase import Phase
from .step_buffers import StepBuffers


class PhaseLaw(Protocol):
    """What every phase's law does in a step."""

    #: Whether the law evaluates the regressor (``Y_aᵀ`` of the step is then readable).
    uses_regressor: bool

    def run(self, q: FloatArray, dq: FloatArray, JS: FloatArray, dt: float) -> None:
        """Propose the estimates and write the torque for measured ``(q, q̇)`` and ``S J``."""

    def commit(self) -> None:
        """Make the proposal of the last :meth:`run` current."""


class _RegressorLaw:
    """Law (8) on the regressor ``Y_aᵀ``: the free and identify phases.

    Args:
        buffers: The step's buffers.
        regressor: The Slotine–Li regressor (eq. 2).
        gain: ``K_πa⁻¹`` (:class:`~.laws.EuclideanLaw`).
        consistent: The log-Cholesky law for ``π̂``, or ``None`` (Euclidean).
        limits: The controller's limits.
        frozen: The RNEA models, told that ``π̂`` moved.
    """

    uses_regressor = True
    adapt_wrench = True

    def __init__(
        self,
        buffers: StepBuffers,
        regressor: Regressor,
        gain: EuclideanLaw,
        consistent: LogCholeskyLaw | None,
        limits: Limits,
        frozen: FrozenParameterDynamics,
    ) -> None:
        self.buffers, self.regressor, self.gain = buffers, regressor, gain
        self.consistent, self.limits, self.frozen = consistent, limits, frozen
        estimate = buffers.estimate
        p = estimate.n_params
        # Views made once (a slice costs ~0.2 µs per step) of the buffers never swapped.
        self._gradient_parameters = estimate.gradient[:p]
        self._step_parameters, self._step_wrench = estimate.step[:p], estimate.step[p:-1]
        initial = limits.initial_estimates
        self._initial_parameters, self._initial_wrench = initial[:p], initial[p:]
        # The log-Cholesky law restrains π̂ in its own coordinates and keeps it physical.
        self._limit_parameters = consistent is None
        self._limited = bool(limits.limits)

    def run(self, q: FloatArray, dq: FloatArray, JS: FloatArray, dt: float) -> None:
        """Propose ``π̂_a⁺`` by (8) and write ``u = Y_a π̂_a⁺`` (eq. 7)."""
        buffers = self.buffers
        estimate, mixing, Y_aT = buffers.estimate, buffers.mixing, buffers.Y_aT
        self.regressor.evaluate_polarized(
            q,
            dq,
            mixing.dq_r,
            mixing.ddq_r,
            mixing.half_sum,
            mixing.half_difference,
            buffers.Y_T,
            transposed=True,
        )
        buffers.JS_rows[...] = JS
        current, proposed, step = estimate.current, estimate.proposed, estimate.step
        Y_aT.dot(mixing.sigma_dt, out=estimate.gradient)  # dt Y_aᵀ σ
        self.gain.advance(estimate.gradient, step, self.adapt_wrench)
        consistent = self.consistent
        if consistent is not None:
            consistent.advance(
                estimate.parameters,
                self._gradient_parameters,
                self._step_parameters,
                self.limits,
                mixing.sigma,
                dt,
            )
        if self._limited:
            self._limit(mixing.sigma, dt)
        else:
            np.add(current, step, out=proposed)
        if consistent is not None:  # exactly π(θ), not π̂ + (π(θ) − π̂)
            estimate.proposed_parameters[...] = consistent.parameters
        tau = buffers.tau
        proposed.dot(Y_aT, out=tau)  # Y_a π̂_a + K_D σ, eq. (7)
        if self._limited and self.limits.exceeds(tau):
            proposed[:] = current
            step[:] = 0.0
            if consistent is not None:
                consistent.cancel()
            proposed.dot(Y_aT, out=tau)
            self.limits.saturate(tau)

    def _limit(self, sigma: FloatArray, dt: float) -> None:
        """Restrain the increment of what adapts, propose ``π̂_a⁺ = π̂_a + Δπ̂_a`` and project it."""
        estimate, limits = self.buffers.estimate, self.limits
        if self._limit_parameters and self.adapt_wrench:  # all of [π̂; ĥ] in one call
            initial = limits.initial_estimates
            limits.restrain(estimate.estimates, estimate.step_estimates, initial, sigma, dt)
        elif self._limit_parameters:
            limits.restrain(
                estimate.parameters, self._step_parameters, self._initial_parameters, sigma, dt
            )
        elif self.adapt_wrench:
            limits.restrain(estimate.wrench, self._step_wrench, self._initial_wrench, sigma, dt)
        np.add(estimate.current, estimate.step, out=estimate.proposed)
        if self._limit_parameters:
            limits.project_parameters(estimate.proposed_parameters)
        if self.adapt_wrench:
            limits.project_wrench(estimate.proposed_wrench)
        if limits.projects:
            np.subtract(estimate.proposed, estimate.current, out=estimate.step)

    def commit(self) -> None:
        """``π̂_a⁺`` becomes current; the RNEA models are stale."""
        self.buffers.estimate.commit_parameters()
        if self.consistent is not None:
            self.consistent.commit()
        self.frozen.stale = True


class AdaptAll(_RegressorLaw):
    """The free phase, law (8): ``π̂`` and ``ĥ`` adapt together."""


class AdaptParameters(_RegressorLaw):
    """The identify phase: law (8) on ``π̂`` with ``ĥ`` held, for free motion where
    ``h = 0`` is known."""

    adapt_wrench = False


class _InverseDynamicsLaw:
    """``π̂`` frozen (eq. 14), so ``Y π̂`` is two RNEA passes: the contact and fixed phases.

    Args:
        buffers: The step's buffers.
        frozen: The RNEA models holding ``π̂``.
        gain: ``K_h⁻¹`` (:class:`~.laws.EuclideanLaw`).
        limits: The controller's limits.
    """

    uses_regressor = False

    def __init__(
        self,
        buffers: StepBuffers,
        frozen: FrozenParameterDynamics,
        gain: EuclideanLaw,
        limits: Limits,
    ) -> None:
        self.buffers, self.frozen, self.gain, self.limits = buffers, frozen, gain, limits
        self._initial_wrench = limits.initial_estimates[buffers.estimate.n_params :]
        self._limited = bool(limits.limits)

    def _torque(self, q: FloatArray, JS: FloatArray, h: FloatArray) -> FloatArray:
        """Write ``u = Y π̂ + K_D σ + F̂ q̇_r + Jᵀ Sᵀ h`` into the torque buffer."""
        buffers = self.buffers
        mixing, tau, product = buffers.mixing, buffers.tau, buffers.product
        self.frozen.evaluate(
            q,
            mixing.dq_r,
            mixing.half_sum,
            mixing.half_difference,
            mixing.ddq_r,
            mixing.damping_id,
            tau,
        )
        h.dot(JS, out=product)
        tau += product
        return tau


class AdaptWrench(_InverseDynamicsLaw):
    """The contact phase, law (15): ``ĥ`` adapts, ``π̂`` frozen (eq. 14)."""

    def run(self, q: FloatArray, dq: FloatArray, JS: FloatArray, dt: float) -> None:
        """Propose ``ĥ⁺`` and write ``u = Y π̂ + Jᵀ Sᵀ ĥ⁺ + K_D σ``."""
        estimate, mixing, limits = self.buffers.estimate, self.buffers.mixing, self.limits
        h, d_h = estimate.wrench, estimate.wrench_step
        JS.dot(mixing.sigma_wrench, out=d_h)  # dt K_h⁻¹ S J σ, eq. (15)
        if not self.gain.wrench_gain_uniform:
            d_h *= self.gain.inverse_wrench_gain
        if self._limited:
            limits.restrain(h, d_h, self._initial_wrench, mixing.sigma, dt)
        proposed = np.add(h, d_h, out=estimate.wrench_proposed)
        if limits.projects:
            limits.project_wrench(proposed)
            np.subtract(proposed, h, out=d_h)
        tau = self._torque(q, JS, proposed)
        if self._limited and limits.exceeds(tau):  # back to the held ĥ
            d_h[:] = 0.0
            product = self.buffers.product
            np.subtract(h, proposed, out=proposed)
            proposed.dot(JS, out=product)
            tau += product
            proposed[:] = h
            limits.saturate(tau)

    def commit(self) -> None:
        """``ĥ⁺`` becomes current (``π̂`` held)."""
        self.buffers.estimate.commit_wrench()


class HoldEstimates(_InverseDynamicsLaw):
    """The fixed phase: nothing adapts; the torque (7) on the held estimates."""

    def run(self, q: FloatArray, dq: FloatArray, JS: FloatArray, dt: float) -> None:
        """Write ``u = Y π̂ + Jᵀ Sᵀ ĥ + K_D σ``."""
        tau = self._torque(q, JS, self.buffers.estimate.wrench)
        if self._limited and self.limits.exceeds(tau):
            self.limits.saturate(tau)

    def commit(self) -> None:
        """Nothing adapted."""
        self.buffers.estimate.hold()


def phase_laws(
    buffers: StepBuffers,
    regressor: Regressor,
    frozen: FrozenParameterDynamics,
    gain: EuclideanLaw,
    consistent: LogCholeskyLaw | None,
    limits: Limits,
) -> dict[Phase, PhaseLaw]:
    """The law of every phase, on one set of buffers."""
    return {
        Phase.FREE: AdaptAll(buffers, regressor, gain, consistent, limits, frozen),
        Phase.IDENTIFY: AdaptParameters(buffers, regressor, gain, consistent, limits, frozen),
        Phase.CONTACT: AdaptWrench(buffers, frozen, gain, limits),
        Phase.FIXED: HoldEstimates(buffers, frozen, gain, limits),
    }
