"""The parameter laws of (8): how one step moves ``π̂_a``, each owning its buffers.

Both laws take the step's gradient ``g = dt · Y_aᵀ σ`` (shape (n_params + r + 1,), the last
entry multiplies ``K_D σ`` in ``Y_a π̂_a`` and never moves) and write the increment of the
estimate in place; nothing is allocated per step.

* :class:`EuclideanLaw`: the paper's ``Δπ̂_a = K_πa⁻¹ g`` (eq. 8), with the per-phase gain
  (``identify`` holds ``ĥ``).
* :class:`LogCholeskyLaw`: the parameter block moved in log-Cholesky coordinates ``θ``
  (Rucker & Wensing 2022), so ``π̂ = π(θ)`` is a physical rigid body at every step.
"""

from __future__ import annotations

import math

import numpy as np

from .._validation import FloatArray, positive_diagonal
from ..dynamics.log_cholesky import LogCholeskyMap
from ..dynamics.physical import nonnegative_indices
from ..dynamics.regressor import Regressor
from ..errors import InvalidArgument
from .gains import Gains
from .limits import Limits

#: Largest change of a log-Cholesky coordinate per step. The coordinates are logarithms
#: (``θ = log √m``, ``log`` of the Cholesky diagonal), so 0.05 is a 5 % change of a mass or
#: a principal length per step. Near-degenerate bodies of a URDF (a rod's zero inertia
#: about its axis) have coordinates at −10 or below, where a Euclidean-sized step in ``π``
#: is an enormous step in ``θ`` (``J₀⁻¹`` is huge there); without the bound one such step
#: overflows ``exp``.
LOG_CHOLESKY_TRUST = 0.05
#: Relative floor ``μ`` of the log-Cholesky gain (see :meth:`LogCholeskyLaw.set_gain`).
#: 1e-4 let the xArm7's and Kinova's identification diverge within 0.3 s; 1e-3 and 1e-2
#: both ran.
LOG_CHOLESKY_FLOOR = 1e-3
#: A choice of ``relinearization`` for :class:`LogCholeskyLaw` (the identification of
#: one's own arm, ``identification_first``, runs it): the largest move of a body's log-mass
#: ``α`` (``m = e^{2α}``) from where ``K_θ`` was linearised before it is linearised again.
#: All ten of a body's
#: parameters scale as ``e^{2α}``, so ``π``'s rate under a fixed ``K_θ`` grows as
#: ``e^{4Δα}``: 0.3 keeps it within 3.3× of ``K_π``'s. With ``K_θ`` fixed at ``π̂(0)``, a
#: finger learning a payload 88 % of its own mass (its tip body 8× heavier, ``Δα = 1.07``)
#: adapted 70× faster than designed and diverged within 2 s.
LOG_CHOLESKY_RELINEARIZATION = 0.3


class EuclideanLaw:
    """Law (8) on ``π̂_a = [π̂; ĥ; 1]``: ``Δπ̂_a = K_πa⁻¹ dt Y_aᵀ σ``.

    ``K_πa = diag(K_π, K_h)`` (the constant 1 never moves). In the ``identify`` phase the
    wrench block of the gain is zero (``ĥ`` held). A diagonal gain is applied as an
    elementwise product, a full ``K_π`` as a matrix product.

    Args:
        gains: :class:`~.gains.Gains` (``k_pi``: scalar, (p,) or SPD (p, p); ``k_h``: (r,)).
        n_params: ``p``, the number of dynamic parameters.
        n_wrench: ``r``, the number of estimated wrench components.
    """

    def __init__(self, gains: Gains, n_params: int, n_wrench: int) -> None:
        p, r = n_params, n_wrench
        k_pi = np.asarray(gains.k_pi, dtype=float)
        if k_pi.ndim == 2:
            if k_pi.shape != (p, p):
                raise InvalidArgument("gains.k_pi", f"a ({p}, {p}) matrix", f"shape {k_pi.shape}")
            inv_k_pi = np.linalg.inv(k_pi)
        else:
            inv_k_pi = np.diag(1.0 / positive_diagonal("gains.k_pi", gains.k_pi, p))
        #: ``K_π⁻¹``, shape (p, p).
        self.inverse_parameter_gain = inv_k_pi
        #: ``K_h⁻¹``, shape (r,) [N/m].
        self.inverse_wrench_gain = 1.0 / positive_diagonal("gains.k_h", gains.k_h, r)
        self.wrench_gain_uniform = bool(
            np.all(self.inverse_wrench_gain == self.inverse_wrench_gain[0])
        )
        uniform = self.wrench_gain_uniform
        self._wrench_factor = float(self.inverse_wrench_gain[0]) if uniform else 1.0
        n_a = p + r + 1
        self._gain_free = np.zeros((n_a, n_a))
        self._gain_free[:p, :p] = inv_k_pi
        self._gain_free[p : p + r, p : p + r] = np.diag(self.inverse_wrench_gain)
        self._gain_identify = self._gain_free.copy()
        self._gain_identify[p : p + r, p : p + r] = 0.0
        diagonal = bool(np.all(inv_k_pi == np.diag(np.diag(inv_k_pi))))
        self._scale_free = np.diag(self._gain_free).copy() if diagonal else None
        self._scale_identify = np.diag(self._gain_identify).copy() if diagonal else None

    def wrench_scale(self, dt: float) -> float:
        """The factor of law (15)'s increment in the mixing map: ``dt K_h⁻¹`` when ``K_h``
        is uniform, else ``dt`` (the per-component ``K_h⁻¹`` is applied after)."""
        return dt * self._wrench_factor

    def advance(self, gradient: FloatArray, out: FloatArray, adapt_wrench: bool) -> None:
        """Write ``Δπ̂_a = K_πa⁻¹ gradient`` into ``out``; ``ĥ`` held unless
        ``adapt_wrench`` (the free phase; the identify phase holds it)."""
        scale = self._scale_free if adapt_wrench else self._scale_identify
        if scale is not None:
            np.multiply(gradient, scale, out=out)
        else:
            (self._gain_free if adapt_wrench else self._gain_identify).dot(gradient, out=out)


class LogCholeskyLaw:
    """Law (8) for ``π̂`` in log-Cholesky coordinates: ``θ⁺ = θ + K_θ⁻¹ (∂π/∂θ)ᵀ g``.

    Each body's 10 parameters are adapted in log-Cholesky coordinates ``θ`` (friction and
    rotor inertia as ``log``), with ``K_θ = J₀ᵀ K_π J₀ + μ I`` (``J₀ = ∂π/∂θ`` at
    ``π̂(0)``, so both laws start with similar rates, and with ``relinearization`` again
    wherever a body's log-mass has moved that much from there, so that they keep them; the
    floor ``μ`` bounds the rate of coordinates that barely move ``π``), a trust region of
    :data:`LOG_CHOLESKY_TRUST` per coordinate and step, and the estimate held on an
    ``exp`` overflow. The Lyapunov argument (9)–(10) is not claimed for this law (``V``'s
    parameter term is not quadratic in ``θ``).

    Args:
        regressor: The full (not base) regressor.
        initial_parameters: ``π̂(0)``, shape (p,), physically consistent.
        inverse_parameter_gain: ``K_π⁻¹``, shape (p, p).
        relinearization: Linearise ``K_θ`` again where a body's log-mass has moved this
            much (e.g. :data:`LOG_CHOLESKY_RELINEARIZATION`); ``None``: never.
    """

    def __init__(
        self,
        regressor: Regressor,
        initial_parameters: FloatArray,
        inverse_parameter_gain: FloatArray,
        relinearization: float | None = None,
    ) -> None:
        if regressor.base is not None:
            raise InvalidArgument(
                "parametrization",
                "'euclidean' with a base-parameter regressor (log-Cholesky coordinates "
                "are per body)",
                "'log-cholesky'",
            )
        p = regressor.n_params
        # A friction or rotor inertia the URDF sets to 0 (Tiago's torso) has no logarithm:
        # then those entries are max(θ, 0), which holds 0 and adapts once θ > 0.
        nonnegative = np.asarray(initial_parameters, dtype=float)[nonnegative_indices(regressor)]
        self.map = LogCholeskyMap(
            regressor, nonnegative="clip" if np.any(nonnegative == 0) else "log"
        )
        self.initial = self.map.to_coordinates(initial_parameters)
        self.theta = self.initial.copy()
        #: ``π(θ)`` of the current ``θ``, as :meth:`LogCholeskyMap.write_parameters` gives it
        #: (the pullback's ``∂π/∂α = 2π`` reads it instead of evaluating the map again).
        self._theta_parameters = np.zeros(p)
        self.map.write_parameters(self.theta, self._theta_parameters)
        self._overflow = False
        #: Whether the map's last evaluation was ``π(θ)`` of the current ``θ`` (then the
        #: next pullback reuses its exponentials).
        self._loaded = True
        self._theta_next = np.zeros(p)
        self._pullback = np.zeros(p)
        self._step = np.zeros(p)
        #: ``π(θ⁺)`` of the last :meth:`advance`, shape (p,), read before :meth:`commit`
        #: (which swaps it with the current ``θ``'s buffer: afterwards it is scratch).
        self.parameters = np.zeros(p)
        self._abs = np.zeros(p)
        self._finite = np.zeros(p, dtype=bool)
        self._advanced = False
        self._largest_step = 0.0
        #: Where ``K_θ`` was linearised, and a bound on how far ``α`` has moved since.
        self._log_masses = 10 * np.setdiff1d(np.arange(self.map.n_bodies), self.map.massless)
        self._linearized = self.initial.copy()
        self._moved = 0.0
        self._relinearization = math.inf if relinearization is None else relinearization
        self.set_gain(inverse_parameter_gain)

    def set_gain(self, inverse_parameter_gain: FloatArray) -> None:
        """``K_θ = J₀ᵀ K_π J₀ + μ I`` with ``μ = 1e-3 λ_max(J₀ᵀ K_π J₀)``, ``J₀`` at the
        point of linearisation (``θ(0)``, then wherever a log-mass has moved
        ``relinearization`` from the last).

        The floor bounds the adaptation rate of coordinates that barely move ``π`` (a thin
        link's log-inertia about its axis, where ``J₀``'s column is ~0): without it their
        rate ``∝ 1/‖J₀ e_i‖²`` is enormous and the loop diverges.
        """
        self._inverse_parameter_gain = inverse_parameter_gain
        jacobian = self.map.jacobian(self._linearized)
        k_theta = jacobian.T @ np.linalg.solve(inverse_parameter_gain, jacobian)
        k_theta = 0.5 * (k_theta + k_theta.T)
        mu = LOG_CHOLESKY_FLOOR * float(np.linalg.eigvalsh(k_theta)[-1])
        self._gain = np.linalg.inv(k_theta + mu * np.eye(len(self.initial)))

    def _linearize_where_moved(self) -> None:
        """Linearise ``K_θ`` again at ``θ`` if a body's log-mass has moved
        ``relinearization`` from the last point (the bound ``_moved``, the
        sum of the steps' largest entries, spares the distance on most steps)."""
        if self._moved <= self._relinearization:
            return
        masses = self._log_masses
        self._moved = float(np.max(np.abs(self.theta[masses] - self._linearized[masses])))
        if self._moved > self._relinearization:
            self._linearized = self.theta.copy()
            self._moved = 0.0
            self.set_gain(self._inverse_parameter_gain)

    def reset(self) -> None:
        """Back to ``θ(0)``, ``K_θ`` linearised there."""
        self.theta = self.initial.copy()
        self.map.write_parameters(self.theta, self._theta_parameters)
        self._loaded = True
        self._moved = 0.0
        if not np.array_equal(self._linearized, self.initial):
            self._linearized = self.initial.copy()
            self.set_gain(self._inverse_parameter_gain)

    def set_parameters(self, parameters: FloatArray) -> None:
        """Restart from ``π̂ = parameters`` (shape (p,))."""
        self.theta = self.map.to_coordinates(parameters)
        self.map.write_parameters(self.theta, self._theta_parameters)
        self._loaded = True
        self._moved = math.inf  # measure the distance
        self._linearize_where_moved()

    def advance(
        self,
        current: FloatArray,
        gradient: FloatArray,
        out: FloatArray,
        limits: Limits,
        sigma: FloatArray,
        dt: float,
    ) -> None:
        """Write ``π(θ⁺) − current`` into ``out`` (shape (p,)) for ``gradient = dt Yᵀ σ``.

        The restraining ``limits`` (dead zone, leakage) act on ``θ``, before the trust
        region.
        """
        self.map.write_pullback(
            self.theta, gradient, self._pullback, self._theta_parameters, self._loaded
        )
        self._loaded = False
        step = self._step
        self._gain.dot(self._pullback, out=step)
        limits.restrain(self.theta, step, self.initial, sigma, dt)
        largest = float(np.abs(step, out=self._abs).max())
        if largest > LOG_CHOLESKY_TRUST:  # a trust region on the log coordinates
            step *= LOG_CHOLESKY_TRUST / largest
            largest = LOG_CHOLESKY_TRUST
        self._largest_step = largest
        np.add(self.theta, step, out=self._theta_next)
        self.map.write_parameters(self._theta_next, self.parameters)
        self._overflow = not np.isfinite(self.parameters, out=self._finite).all()
        if self._overflow:  # exp overflow: hold θ (and π̂)
            self.parameters[:] = current
            self._theta_next[:] = self.theta
        np.subtract(self.parameters, current, out=out)
        self._advanced = True

    def cancel(self) -> None:
        """Drop the last :meth:`advance` (a saturated step does not adapt)."""
        self._advanced = False

    def commit(self) -> None:
        """Make the last :meth:`advance` the current ``θ``."""
        if self._advanced:
            self.theta, self._theta_next = self._theta_next, self.theta
            if not self._overflow:  # π(θ⁺) was computed (the map's last evaluation)
                self.parameters, self._theta_parameters = self._theta_parameters, self.parameters
                self._loaded = True
                self._moved += self._largest_step
                if self._moved > self._relinearization:
                    self._linearize_where_moved()
            self._advanced = False
