"""What an inexact model hides in a sensorless wrench estimate.

In contact ``π̂`` is frozen (law 15), so at a steady state the torque the model gets wrong,
``Y (π − π̂) = Y_b (β − β̂)``, is balanced by the wrench estimate through ``Jᵀ Sᵀ ĥ``
(eqs. 3–4): ``ĥ − h ≈ P Y_b (β − β̂)`` with ``P = (S J Jᵀ Sᵀ)⁻¹ S J`` (r × nv), the map of
:mod:`.stiction`. With ``Cov(β̂) = C``, component ``i`` of the estimate errs by a standard
deviation

    s_i = sqrt(P_i Y_b C Y_bᵀ P_iᵀ)   [N, N m]

and the bound is ``COVERAGE · s_i``. ``C`` comes from the identification's weighted least
squares (:mod:`.identification`), whose noise model is each joint's residual variance: a
model error that no parameter explains widens it. Without a fit it comes from the accuracy
the user states for the prior (:func:`prior_base_covariance`). After a tare (the estimate
zeroed out of contact, at a state ``t``: :mod:`~adaptive_interaction.control.
contact_detection`), the estimate used is ``ĥ − b`` with ``b = P_t Y_b,t (β − β̂)``, so
``P Y_b`` becomes ``P Y_b − P_t Y_b,t``: the part of the model error that differs between
the two states.

The bound is of the estimate's bias, not of its noise: it is compared with the error of a
mean over a window (the metrics' final second), where the noise of ``ĥ`` averages out.
"""

from __future__ import annotations

import numpy as np

from .._validation import FloatArray
from ..dynamics import BaseParameters

#: Standard deviations in the bound: 3 (a Gaussian error lies inside it 99.7 % of the time).
COVERAGE = 3.0


def model_bounds(
    wrench_jacobians: FloatArray,
    base_regressors: FloatArray,
    base_covariance: FloatArray,
    tare: tuple[FloatArray, FloatArray] | None = None,
) -> FloatArray:
    """The model bound on ``|ĥ − h|`` (``|ĥ − b − h|`` after a tare) per estimated
    component for ``N`` states.

    Args:
        wrench_jacobians: ``S J`` at each state, shape (N, r, nv).
        base_regressors: ``Y_b`` at each state, shape (N, nv, n_base).
        base_covariance: ``Cov(β̂)``, shape (n_base, n_base).
        tare: ``(S J, Y_b)`` at the state of the tare, shapes (r, nv), (nv, n_base).

    Returns:
        ``COVERAGE · s`` per state and component, shape (N, r) [N, N m] (``inf`` where
        ``S J`` loses rank).
    """
    gram = wrench_jacobians @ wrench_jacobians.transpose(0, 2, 1)
    rank = np.linalg.matrix_rank(gram)
    full = rank == gram.shape[-1]
    bounds = np.full(wrench_jacobians.shape[:2], np.inf)
    if not np.any(full):
        return bounds
    projection = np.linalg.solve(gram[full], wrench_jacobians[full])
    mapped = projection @ base_regressors[full]
    if tare is not None:
        jacobian, regressor = tare
        mapped = mapped - np.linalg.solve(jacobian @ jacobian.T, jacobian) @ regressor
    variance = np.einsum("nri,ij,nrj->nr", mapped, base_covariance, mapped)
    bounds[full] = COVERAGE * np.sqrt(np.maximum(variance, 0.0))
    return bounds


def prior_base_covariance(
    base: BaseParameters, prior: FloatArray, n_inertial: int, relative: float
) -> FloatArray:
    """``Cov(β)`` of a prior whose bodies are each off by one common relative factor.

    A URDF's inertias come from CAD: a body's mass, first and second moments scale together
    with its density, so each body's ten inertial parameters are modelled as
    ``π_b (1 + ε_b)`` with ``ε_b`` of standard deviation ``relative``, independent between
    bodies; friction and rotor inertia as exact. Then ``Cov(π)`` is block diagonal with
    blocks ``relative² π_b π_bᵀ``, and ``Cov(β) = E Cov(π) Eᵀ``.

    Args:
        base: The base parameters of the regressor.
        prior: ``π_0``, shape (n_full,).
        n_inertial: Number of inertial parameters (10 per body, first in ``π``).
        relative: Standard deviation of each body's factor, >= 0 (0.01: 1 %).
    """
    covariance = np.zeros((base.n_full, base.n_full))
    for start in range(0, n_inertial, 10):
        body = prior[start : start + 10]
        covariance[start : start + 10, start : start + 10] = relative**2 * np.outer(body, body)
    matrix = base.matrix
    result: FloatArray = matrix @ covariance @ matrix.T
    return result
