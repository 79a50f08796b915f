"""Excitation of the regressor's columns along a trajectory: column energy and information matrix.

Along samples ``(q, q̇, q̈)`` of a trajectory, evaluated with perfect tracking
(``q̇_r = q̇``, ``q̈_r = q̈``), the information matrix of eq. (12)::

    M = mean_k Y_kᵀ W Y_k        (n_params, n_params)

sets the speed of the adaptation law (8) per direction of ``π``: the tracking error settles at
``σ ≈ −(K_D + F)⁻¹ Y π̃``, so with ``W = (K_D + F)⁻¹`` the averaged error dynamics of ``π̃``
is ``−K_π M π̃``. Its diagonal (with ``W = 1``) is the column energy ``mean_k ‖Y_k e_j‖²``.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Protocol

import numpy as np
import pinocchio as pin

from .._validation import FloatArray, vector
from ..errors import InvalidArgument

Samples = Iterable[tuple[FloatArray, FloatArray, FloatArray]]


class Evaluator(Protocol):
    """What the excitation measures need of a regressor (e.g. a
    :class:`~adaptive_interaction.dynamics.regressor.Regressor`)."""

    model: pin.Model
    n_params: int

    def evaluate(
        self, q: FloatArray, dq: FloatArray, dq_r: FloatArray, ddq_r: FloatArray, out: FloatArray
    ) -> None:
        """Write ``Y(q, q̇, q̇_r, q̈_r)`` (nv, n_params) into ``out``, zero-initialised."""


def _regressors(regressor: Evaluator, samples: Samples) -> Iterable[FloatArray]:
    """``Y_k`` (nv, n_params) per sample, in one reused buffer (checked ``q, q̇, q̈``)."""
    nq, nv = regressor.model.nq, regressor.model.nv
    Y = np.zeros((nv, regressor.n_params))
    for q, dq, ddq in samples:
        q, dq, ddq = vector("q", q, nq), vector("dq", dq, nv), vector("ddq_r", ddq, nv)
        regressor.evaluate(q, dq, dq, ddq, Y)
        yield Y


def column_energy(regressor: Evaluator, samples: Samples) -> FloatArray:
    """Mean square of each regressor column along ``(q, q̇, q̈)`` samples, shape (n_params,).

    Evaluated with ``q̇_r = q̇`` and ``q̈_r = q̈`` (perfect tracking). Dividing it by a rate
    gives a diagonal ``K_π`` that equalises the adaptation speed of all parameters
    (a diagonal Gauss–Newton preconditioner of law (8)).

    Args:
        regressor: The regressor.
        samples: ``(q, q̇, q̈)`` per sample, shapes (nq,), (nv,), (nv,).

    Returns:
        ``mean_k Σ_i Y_k[i, j]²`` per column ``j``, in the square of the column's torque
        units per parameter unit.

    Raises:
        InvalidArgument: A sample has a wrong shape, or there is none.
    """
    total = np.zeros(regressor.n_params)
    count = 0
    for Y in _regressors(regressor, samples):
        total += np.einsum("ij,ij->j", Y, Y)
        count += 1
    if count == 0:
        raise InvalidArgument("samples", "at least one (q, dq, ddq) sample", "none")
    return total / count


def information_matrix(
    regressor: Evaluator, samples: Samples, weights: FloatArray | None = None
) -> FloatArray:
    """Mean ``Yᵀ W Y`` along ``(q, q̇, q̈)`` samples, shape (n_params, n_params) (eq. 12).

    Evaluated with ``q̇_r = q̇``, ``q̈_r = q̈`` (perfect tracking of the samples).
    ``weights`` is the diagonal of ``W`` (nv,), default ones. With ``W = (K_D + F)⁻¹``
    it is the matrix that sets the speed of law (8) per direction, since the tracking
    error settles at ``σ ≈ −(K_D + F)⁻¹ Y π̃``.

    Args:
        regressor: The regressor.
        samples: ``(q, q̇, q̈)`` per sample, shapes (nq,), (nv,), (nv,).
        weights: Diagonal of ``W``, shape (nv,); default ones.

    Raises:
        InvalidArgument: A sample or ``weights`` has a wrong shape, or there is no sample.
    """
    nv = regressor.model.nv
    w = np.ones(nv) if weights is None else vector("weights", weights, nv)
    total = np.zeros((regressor.n_params, regressor.n_params))
    count = 0
    for Y in _regressors(regressor, samples):
        total += Y.T @ (w[:, None] * Y)
        count += 1
    if count == 0:
        raise InvalidArgument("samples", "at least one (q, dq, ddq) sample", "none")
    return total / count


def excited_columns(information: FloatArray) -> tuple[FloatArray, np.ndarray]:
    """Column scales ``√M_ii`` of an information matrix and the mask of excited columns.

    A column counts as excited when its mean square exceeds 1e-12 of the largest; the
    scale of an unexcited column is set to the largest one (so dividing by it is safe).

    Args:
        information: ``M`` (n, n), e.g. from :func:`information_matrix`.

    Returns:
        ``(scale, excited)``, shapes (n,) and (n,) (bool).
    """
    diagonal = np.diag(information)
    largest = float(diagonal.max()) if diagonal.size else 0.0
    excited = diagonal > 1e-12 * max(largest, 1e-300)
    return np.sqrt(np.where(excited, diagonal, largest or 1.0)), excited
