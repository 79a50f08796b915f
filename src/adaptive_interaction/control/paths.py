"""The two ways a step computes the torque (7) and the estimates' proposal.

* :class:`RegressorPath` (phases ``free``, ``identify``): law (8) needs ``Y_aᵀ``, so the
  regressor is evaluated and the torque is the product ``Y_a π̂_a⁺``.
* :class:`InverseDynamicsPath` (``contact``, ``fixed``): ``π̂`` is frozen (eq. 14), so
  ``Y π̂`` is two RNEA passes (:mod:`.frozen_dynamics`) and only ``ĥ`` moves, by law (15).

On a step where the torque exceeds the safeguards' limit, the torque of (7) is not the one
applied, so adaptation pauses: the proposal is rolled back to the held estimate and the
torque is clipped.
"""

from __future__ import annotations

import numpy as np

from .._validation import FloatArray
from ..dynamics.regressor import Regressor
from .estimate import AugmentedEstimate
from .frozen_dynamics import FrozenParameterDynamics
from .laws import EuclideanLaw, LogCholeskyLaw
from .mixing import ErrorMixing
from .phase import Phase
from .safeguards import EstimateGuard


class RegressorPath:
    """Law (8) (or its ``identify`` variant) and the torque ``Y_a π̂_a⁺ + K_D σ``.

    Args:
        regressor: The Slotine–Li regressor (eq. 2).
        mixing: The step's error vectors.
        rows: ``Y_aᵀ`` (p + r + 1, nv), whose last row is the mixing map's ``K_D σ``.
        estimate: ``π̂_a``.
        tau: The torque buffer (nv,).
    """

    def __init__(
        self,
        regressor: Regressor,
        mixing: ErrorMixing,
        rows: FloatArray,
        estimate: AugmentedEstimate,
        tau: FloatArray,
    ) -> None:
        self.regressor, self.mixing, self.rows = regressor, mixing, rows
        self.estimate, self.tau = estimate, tau
        p = estimate.n_params
        # Views made once (a slice costs ~0.2 µs per step): Yᵀ, S J's rows of Y_aᵀ, and the
        # parameter blocks of the buffers that are never swapped.
        self._Y_T, self._JS_rows = rows[:p], rows[p:-1]
        self._gradient_parameters, self._step_parameters = estimate.gradient[:p], estimate.step[:p]

    def run(
        self,
        q: FloatArray,
        dq: FloatArray,
        JS: FloatArray,
        phase: Phase,
        law: EuclideanLaw,
        consistent: LogCholeskyLaw | None,
        guard: EstimateGuard | None,
        dt: float,
    ) -> None:
        """Propose ``π̂_a⁺`` and write the torque for measured ``(q, q̇)`` and ``S J``."""
        estimate, mixing, Y_aT = self.estimate, self.mixing, self.rows
        p = estimate.n_params
        self.regressor.evaluate_polarized(
            q,
            dq,
            mixing.dq_r,
            mixing.ddq_r,
            mixing.half_sum,
            mixing.half_difference,
            self._Y_T,
            transposed=True,
        )
        self._JS_rows[...] = JS
        current, proposed, step = estimate.current, estimate.proposed, estimate.step
        gradient = estimate.gradient
        Y_aT.dot(mixing.sigma_dt, out=gradient)  # dt Y_aᵀ σ
        law.advance(phase, gradient, step)
        start = 0
        if consistent is not None:
            gradient_p, step_p = self._gradient_parameters, self._step_parameters
            consistent.advance(estimate.parameters, gradient_p, step_p, guard, mixing.sigma, dt)
            start = p
        if guard is not None:
            stop = p + estimate.n_wrench if phase is Phase.FREE else p
            _guard(estimate, guard, (start, stop), mixing.sigma, dt)
            np.subtract(proposed, current, out=step)
        else:
            np.add(current, step, out=proposed)
        if consistent is not None:  # exactly π(θ), not π̂ + (π(θ) − π̂)
            estimate.proposed_parameters[...] = consistent.parameters
        tau = self.tau
        proposed.dot(Y_aT, out=tau)  # Y_a π̂_a + K_D σ, eq. (7)
        if guard is not None and guard.exceeds_limit(tau):
            proposed[:] = current
            step[:] = 0.0
            if consistent is not None:
                consistent.cancel()
            proposed.dot(Y_aT, out=tau)
            guard.saturate(tau)


def _guard(
    estimate: AugmentedEstimate,
    guard: EstimateGuard,
    window: tuple[int, int],
    sigma: FloatArray,
    dt: float,
) -> None:
    """Restrain the step of ``π̂_a[start:stop]`` (``window``), propose ``π̂_a⁺`` and
    project it; the usual window, all of ``[π̂; ĥ]``, through the estimate's views."""
    start, stop = window
    current, proposed, step = estimate.current, estimate.proposed, estimate.step
    whole = start == 0 and stop == len(estimate.estimates)
    if stop > start:
        if whole:
            guard.restrain(
                estimate.estimates, estimate.step_estimates, guard.initial_estimates, sigma, dt
            )
        else:
            reference = guard.initial_estimates[start:stop]
            guard.restrain(current[start:stop], step[start:stop], reference, sigma, dt)
    np.add(current, step, out=proposed)
    if stop > start:
        guard.project(estimate.proposed_estimates if whole else proposed[start:stop], start, stop)


class InverseDynamicsPath:
    """Law (15) in ``contact`` (nothing in ``fixed``) and the torque by RNEA (eq. 14).

    Args:
        frozen: The RNEA models holding ``π̂``.
        mixing: The step's error vectors.
        estimate: ``π̂_a``.
        tau: The torque buffer (nv,).
    """

    def __init__(
        self,
        frozen: FrozenParameterDynamics,
        mixing: ErrorMixing,
        estimate: AugmentedEstimate,
        tau: FloatArray,
    ) -> None:
        self.frozen, self.mixing, self.estimate, self.tau = frozen, mixing, estimate, tau
        self._product = np.zeros(len(tau))

    def run(
        self,
        q: FloatArray,
        JS: FloatArray,
        phase: Phase,
        law: EuclideanLaw,
        guard: EstimateGuard | None,
        dt: float,
    ) -> None:
        """Propose ``ĥ⁺`` (contact) and write the torque ``Y π̂ + Jᵀ Sᵀ ĥ⁺ + K_D σ``."""
        estimate, mixing, product = self.estimate, self.mixing, self._product
        p = estimate.n_params
        h = estimate.wrench
        if phase is Phase.CONTACT:
            d_h = estimate.wrench_step
            JS.dot(mixing.sigma_wrench, out=d_h)  # dt K_h⁻¹ S J σ, eq. (15)
            if not law.wrench_gain_uniform:
                d_h *= law.inverse_wrench_gain
            if guard is not None:
                stop = p + estimate.n_wrench
                reference = guard.initial_estimates[p:stop]
                guard.restrain(h, d_h, reference, mixing.sigma, dt)
                h = np.add(h, d_h, out=estimate.wrench_proposed)
                guard.project(h, p, stop)
                np.subtract(h, estimate.wrench, out=d_h)
            else:
                h = np.add(h, d_h, out=estimate.wrench_proposed)
        tau = self.tau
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
        if guard is not None and guard.exceeds_limit(tau):
            if phase is Phase.CONTACT:  # back to the held ĥ
                estimate.wrench_step[:] = 0.0
                held, proposed = estimate.wrench, estimate.wrench_proposed
                np.subtract(held, proposed, out=proposed)
                proposed.dot(JS, out=product)
                tau += product
                proposed[:] = held
            guard.saturate(tau)
