"""Offline identification from recorded free motion: weighted least squares, then physical.

The identification model is eq. (1) in free motion (``h = 0``) written in regressor form
(2) with ``q̇_r = q̇``, ``q̈_r = q̈``: ``Y(q, q̇, q̇, q̈) π = τ``. Stacking ``N`` samples,
``W π = τ_s`` (``N nv`` rows). Two estimates, as the identification literature does
(Gautier, "Numerical calculation of the base inertial parameters of robots", 1990;
Gautier & Poignet, "Extended Kalman filtering and weighted least squares dynamic
identification of robot", 2001; Wensing, Kim & Slotine, RA-L 2018; FIGAROH, Pinocchio's
identification toolbox):

1. **Base parameters by weighted least squares.** ``β̂ = argmin ‖Σ^{-1/2}(W_b β − τ_s)‖²``
   on the base columns ``W_b`` (``W π = W_b E π``), with ``Σ = diag(σ_j²)`` the per-joint
   residual variance of an ordinary least-squares fit (``σ_j² = ‖r_j‖² / (N − n_b / nv)``).
2. **A physically consistent full vector.** In the log-Cholesky coordinates ``θ`` of
   :class:`~adaptive_interaction.dynamics.LogCholeskyMap` (every ``θ`` is physical), started
   from a prior ``π_0`` (the URDF), ``scipy.optimize.least_squares`` minimises
   ``‖Σ^{-1/2}(W π(θ) − τ_s)‖² + ρ² ‖θ − θ_0‖² · N nv``; the small prior term
   (``ρ`` = ``prior_weight``) picks, among the full vectors the data cannot tell apart,
   the one nearest the URDF. Friction and armature entries are bounded ``>= 0``.

Accelerations are not measured: :func:`joint_accelerations` differentiates the velocity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import least_squares

from .._validation import FloatArray, positive_scalar, vector
from ..dynamics import BaseParameters, LogCholeskyMap, Regressor
from ..errors import InvalidArgument

#: Bound on each log-Cholesky coordinate in the physical fit.
COORDINATE_BOUND = 50.0

__all__ = [
    "OfflineFit",
    "joint_accelerations",
    "offline_fit",
    "stacked_regressor",
    "weighted_base_fit",
]


@dataclass(frozen=True)
class OfflineFit:
    """The result of :func:`offline_fit`.

    Attributes:
        base_parameters: ``β̂`` by weighted least squares, shape (n_base,).
        parameters: The physically consistent full ``π̂``, shape (n_params,).
        joint_noise: ``σ_j`` [N m], the per-joint residual RMS of the ordinary fit (nv,).
        base_residual: RMS of ``W_b β̂ − τ_s`` [N m].
        physical_residual: RMS of ``W π̂ − τ_s`` [N m].
        condition: Condition number of the column-scaled ``Σ^{-1/2} W_b``.
    """

    base_parameters: FloatArray
    parameters: FloatArray
    joint_noise: FloatArray
    base_residual: float
    physical_residual: float
    condition: float


def joint_accelerations(t: ArrayLike, dq: ArrayLike) -> FloatArray:
    """``q̈`` by second-order central differences of ``q̇`` along ``t`` (N, nv) [rad/s²]."""
    times = np.asarray(t, dtype=float)
    velocities = np.asarray(dq, dtype=float)
    if times.ndim != 1 or velocities.shape[:1] != times.shape or times.size < 3:
        raise InvalidArgument("dq", "(N, nv) velocities at N >= 3 times t", velocities.shape)
    return np.asarray(np.gradient(velocities, times, axis=0))


def stacked_regressor(
    regressor: Regressor,
    q: FloatArray,
    dq: FloatArray,
    ddq: FloatArray,
    coulomb: FloatArray | None = None,
) -> FloatArray:
    """``W`` (N nv, n_params): ``Y(q_k, q̇_k, q̇_k, q̈_k)`` stacked, one block per sample;
    ``coulomb`` (N, nv), if given, replaces the Coulomb columns' smooth sign (a sign
    filtered in parallel with the torque)."""
    if regressor.base is not None:
        raise InvalidArgument("regressor", "a regressor on the full π (base=False)", "base=True")
    n, nv = len(q), regressor.model.nv
    W = np.zeros((n * nv, regressor.n_params))
    for k in range(n):
        regressor.evaluate(q[k], dq[k], dq[k], ddq[k], W[k * nv : (k + 1) * nv])
    if coulomb is not None:
        columns = [i for i, name in enumerate(regressor.parameter_names) if name.endswith(".fc")]
        W.reshape(n, nv, -1)[:, np.arange(nv), columns] = coulomb
    return W


def weighted_base_fit(base_rows: FloatArray, tau: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Step 1 of the module docstring: ``(β̂, σ)`` of the stacked base rows ``W_b``
    (N nv, n_base) against the torques ``tau`` (N, nv): ordinary least squares, each joint's
    residual RMS ``σ_j`` (N − n_base / nv degrees of freedom, floored at 1e-6 of its torque
    RMS: exact simulated data has ``σ ≈ 0``), then least squares weighted by ``1 / σ_j``."""
    n, nv = tau.shape
    y = tau.reshape(-1)
    ols = np.linalg.lstsq(base_rows, y, rcond=None)[0]
    residual = (base_rows @ ols - y).reshape(n, nv)
    dof = max(n - base_rows.shape[1] / nv, 1.0)
    floor = 1e-6 * np.sqrt(np.mean(tau**2, axis=0)) + 1e-12
    sigma = np.maximum(np.sqrt(np.sum(residual**2, axis=0) / dof), floor)
    weights = np.tile(1.0 / sigma, n)
    beta = np.linalg.lstsq(base_rows * weights[:, None], y * weights, rcond=None)[0]
    return beta, sigma


def offline_fit(
    regressor: Regressor,
    q: ArrayLike,
    dq: ArrayLike,
    ddq: ArrayLike,
    tau: ArrayLike,
    *,
    prior: ArrayLike | None = None,
    prior_weight: float = 1e-3,
    base: BaseParameters | None = None,
    max_evaluations: int = 300,
    coulomb: ArrayLike | None = None,
) -> OfflineFit:
    """Weighted least squares on the base parameters, then a physical full ``π̂``.

    Args:
        regressor: The regressor on the full ``π`` (its layout is the result's).
        q, dq, ddq: Measured ``(q, q̇, q̈)`` at ``N`` samples, (N, nq), (N, nv), (N, nv).
        tau: Joint torques applied at those samples, (N, nv) [N m] (free motion).
        prior: ``π_0``, physical, shape (n_params,); default the regressor's URDF values.
        prior_weight: ``ρ`` (module docstring), >= 0, relative to the weighted residual.
        base: The base parameters; default ``BaseParameters.of(regressor)``.
        max_evaluations: Budget of residual evaluations of the physical fit (each costs a
            few ``n_params²`` flops; 300 take about a second on a 7-DOF arm).
        coulomb: The Coulomb columns' smooth sign per sample, (N, nv), in place of
            ``tanh(q̇ / v_c)`` (:func:`stacked_regressor`).

    Raises:
        InvalidArgument: Shapes disagree, or fewer samples than base parameters.
    """
    nv = regressor.model.nv
    Q = np.asarray(q, dtype=float)
    V, A, T = (np.asarray(x, dtype=float) for x in (dq, ddq, tau))
    n = Q.shape[0] if Q.ndim == 2 else 0
    for name, x, width in (
        ("q", Q, regressor.model.nq),
        ("dq", V, nv),
        ("ddq", A, nv),
        ("tau", T, nv),
    ):
        if x.shape != (n, width):
            raise InvalidArgument(name, f"shape ({n}, {width})", x.shape)
    prior_weight = positive_scalar("prior_weight", prior_weight, allow_zero=True)
    base = BaseParameters.of(regressor) if base is None else base
    if n * nv < 2 * base.n_base:
        raise InvalidArgument("q", f"at least {2 * base.n_base // nv + 1} samples", n)
    signs = None if coulomb is None else np.asarray(coulomb, dtype=float).reshape(n, nv)
    W = stacked_regressor(regressor, Q, V, A, signs)
    y = T.reshape(-1)
    Wb = base.select(W)
    beta, sigma = weighted_base_fit(Wb, T)
    weights = np.tile(1.0 / sigma, n)
    Wbw = Wb * weights[:, None]
    scale = np.linalg.norm(Wbw, axis=0)
    singular = np.linalg.svd(Wbw / np.where(scale > 0, scale, 1.0), compute_uv=False)
    pi = _physical_fit(
        regressor, W * weights[:, None], y * weights, prior, prior_weight, max_evaluations
    )
    return OfflineFit(
        base_parameters=beta,
        parameters=pi,
        joint_noise=sigma,
        base_residual=float(np.sqrt(np.mean((Wb @ beta - y) ** 2))),
        physical_residual=float(np.sqrt(np.mean((W @ pi - y) ** 2))),
        condition=float(singular[0] / max(singular[-1], 1e-300)),
    )


def _physical_fit(
    regressor: Regressor,
    Ww: FloatArray,
    yw: FloatArray,
    prior: ArrayLike | None,
    prior_weight: float,
    max_evaluations: int,
) -> FloatArray:
    """``π(θ̂)`` with ``θ̂ = argmin ‖Ww π(θ) − yw‖² + ρ² m ‖θ − θ_0‖²`` (m = rows)."""
    chart = LogCholeskyMap(regressor, nonnegative="clip")
    pi0 = (
        regressor.true_parameters() if prior is None else vector("prior", prior, regressor.n_params)
    )
    theta0 = chart.to_coordinates(pi0)
    rho = prior_weight * np.sqrt(Ww.shape[0])
    # ‖Ww π − yw‖² = ‖R π − Qᵀ yw‖² + const (thin QR): the fit runs on n_params rows.
    Qw, R = np.linalg.qr(Ww)
    rhs = Qw.T @ yw
    # Coordinates within ±COORDINATE_BOUND (masses e^{±100} kg): a trust-region step can
    # not overflow the exponentials.
    lower = np.full(chart.n_params, -COORDINATE_BOUND)
    upper = np.full(chart.n_params, COORDINATE_BOUND)
    lower[chart.nonnegative_indices] = 0.0
    theta0 = np.clip(theta0, lower, upper)

    def residual(theta: FloatArray) -> FloatArray:
        return np.concatenate([R @ chart.to_parameters(theta) - rhs, rho * (theta - theta0)])

    def jacobian(theta: FloatArray) -> FloatArray:
        return np.vstack([R @ chart.jacobian(theta), rho * np.eye(theta.size)])

    result = least_squares(
        residual,
        theta0,
        jac=jacobian,
        bounds=(lower, upper),
        method="trf",
        x_scale="jac",
        max_nfev=max_evaluations,
    )
    return np.asarray(chart.to_parameters(result.x))
