"""Base (identifiable) parameters of the Slotine–Li regressor.

Some columns of the regressor ``Y`` of eq. (2) are zero (the mass of a first link turning
about the gravity axis never shows in the torque) and others are linear combinations of
the rest (the mass of link ``j + 1`` acts like an inertia of link ``j``), for every state.
Only ``n_base`` combinations ``β = E π`` of the ``n_full`` parameters reach the torque::

    Y π = Y_b β   with   β = π_b + K π_d   (E = [I  K] up to a column permutation)

where ``π_b`` are the *base* columns (``indices``) and ``π_d`` the *dependent* ones, whose
columns satisfy ``Y_d = Y_b K`` at every state. An adaptive law (8) on ``β`` instead of
``π`` adapts fewer numbers and no longer drifts along directions the torque cannot see,
and the information matrix ``mean(Y_bᵀ Y_b)`` of eq. (12) becomes non-singular under
persistent excitation.

Numerically (Gautier's method): the regressor is stacked over random states, columns are
scaled to unit norm, a QR decomposition with column pivoting gives the rank, the base
columns are the first independent ones in the natural parameter order, and a second QR of
``[W_b W_d]`` gives ``K = R₁₁⁻¹ R₁₂`` (a triangular solve).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np
import pinocchio as pin
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from .._validation import FloatArray, vector
from ..errors import InvalidArgument

IndexArray = NDArray[np.intp]

#: Default rank tolerance, relative to the largest scaled column: ``1e-8 ≈ √eps``, so a
#: direction below it has ``σ² / σ₀² < eps`` in the information matrix ``Wᵀ W`` (eq. 12):
#: no trajectory excites it beyond rounding and law (8) cannot learn it. On the bundled and
#: example-robot-data arms the kept pivots are all above 0.45 and the dropped ones at
#: rounding level (<= 1e-14), except on kinova, whose URDF writes π as 3.14159265359: its
#: joint axes are tilted from the vertical by 2e-13 rad, which makes link 1's ``mcx, mcy``
#: (columns at 1e-13 of the largest) and a combination of links 2 and 3's ``mcz`` (pivot
#: 9e-10) formally identifiable through gravity. They are dropped, at a cost of 1e-13 of the
#: torque scale in ``Y_b β = Y π``. Dropping a direction whose pivot is ``ε`` perturbs that
#: identity by about ``ε`` times the dependent columns (:attr:`BaseParameters.residual`
#: reports it); a lower tolerance keeps weaker directions and makes ``Y_b`` ill-conditioned.
DEFAULT_TOLERANCE = 1e-8

#: A term of a combination is left out of its name (never out of ``E``) when its scaled
#: coefficient is below this: ``π_d`` then moves the torque by less than a millionth of
#: what the same relative change of ``π_b`` does (rounding, or a URDF's 1e-6 offsets).
NAME_THRESHOLD = 1e-6


@runtime_checkable
class FullRegressor(Protocol):
    """What :meth:`BaseParameters.of` needs of a regressor (e.g. a
    :class:`~adaptive_interaction.dynamics.regressor.Regressor`): its model, the names of
    its full parameter vector ``π`` and the full regressor ``Y`` (nv, n_full_params)."""

    model: pin.Model
    n_full_params: int
    full_parameter_names: tuple[str, ...]

    def evaluate_full(
        self, q: FloatArray, dq: FloatArray, dq_r: FloatArray, ddq_r: FloatArray, out: FloatArray
    ) -> None:
        """Write the full ``Y(q, q̇, q̇_r, q̈_r)`` (eq. 2) into ``out``, zero-initialised."""


@dataclass(frozen=True, eq=False, repr=False)
class BaseParameters:
    """Base parameters ``β = E π`` of a regressor (build with :meth:`BaseParameters.of`).

    Attributes:
        full_names: Names of the ``n_full`` parameters ``π``.
        indices: Base columns in ``π``, increasing, shape (n_base,).
        dependent: The other columns, increasing, shape (n_full − n_base,).
        coefficients: ``K``, shape (n_base, n_full − n_base): ``Y_d = Y_b K`` and
            ``β = π_b + K π_d``.
        matrix: ``E``, shape (n_base, n_full): ``β = E π`` (``E[:, indices] = I``,
            ``E[:, dependent] = K``).
        names: One name per base parameter, the combination it stands for, e.g.
            ``"link2.Izz + 0.25 link3.m"`` (negligible terms left out, see
            :data:`NAME_THRESHOLD`; :attr:`matrix` is exact).
        tolerance: Rank tolerance used (relative, see :meth:`of`).
        samples: Number of random states stacked.
        seed: Seed of the random states.
        qr_diagonal: ``|R_ii| / |R_00|`` of the pivoted QR of the scaled stack, shape
            (n_full,): the gap at ``n_base`` shows how clean the rank decision was.
        residual: Largest ``‖W_b K_s − W_d‖`` over the dependent columns of the unit-scaled
            stack ``W`` (``K_s`` the scaled ``K``): how exactly ``Y_d = Y_b K`` holds,
            relative to each column's size (rounding level, ~1e-15, when the gap is clean).
    """

    full_names: tuple[str, ...]
    indices: IndexArray = field(repr=False)
    dependent: IndexArray = field(repr=False)
    coefficients: FloatArray = field(repr=False)
    matrix: FloatArray = field(repr=False)
    names: tuple[str, ...]
    tolerance: float
    samples: int
    seed: int
    qr_diagonal: FloatArray = field(repr=False)
    residual: float

    def __repr__(self) -> str:
        return (
            f"BaseParameters(n_full={self.n_full}, n_base={self.n_base}, "
            f"tolerance={self.tolerance:g}, samples={self.samples}, seed={self.seed})"
        )

    @property
    def n_base(self) -> int:
        """Number of base parameters."""
        return int(self.indices.size)

    @property
    def n_full(self) -> int:
        """Number of parameters of the full vector ``π``."""
        return len(self.full_names)

    # ------------------------------------------------------------------ construction
    @classmethod
    def of(
        cls,
        regressor: FullRegressor,
        *,
        samples: int = 200,
        tolerance: float = DEFAULT_TOLERANCE,
        seed: int = 0,
    ) -> BaseParameters:
        """Base parameters of ``regressor``'s full parameter vector.

        The full regressor (:meth:`Regressor.evaluate_full`) is stacked over ``samples``
        random states into ``W`` (``samples · nv`` rows): ``q`` uniform within the joint
        limits where they are finite, else in ``[−π, π]`` (continuous and multi-DOF joints
        through ``pin.integrate`` of a uniform tangent vector), ``q̇, q̇_r, q̈_r`` standard
        normal. Columns are scaled to unit norm (parameters in different units become
        comparable); a column whose norm is below ``tolerance`` times the largest is taken
        as zero, since scaling would blow a rounding-level column up into a spurious
        independent one (the Panda has columns at 3e-17 of the largest). The rank is the
        number of pivots of the pivoted QR with ``|R_ii| > tolerance · |R_00|``
        (:data:`DEFAULT_TOLERANCE` says why ``1e-8``).

        The base columns are the first independent columns in the parameter order (column
        ``j`` is base when it is not a combination of the base columns before it), so each
        dependent parameter folds into parameters listed before it, as in the classical
        regrouping (``link2.Izz + 0.25 link3.m``). Should rounding make that greedy choice
        disagree with the rank, the pivoted QR's own columns (sorted) are used. The result
        depends only on the regressor and ``(samples, tolerance, seed)``.

        Args:
            regressor: The regressor, a :class:`FullRegressor` (its full columns are used,
                even with ``base=True``).
            samples: Number of random states, at least ``2 n_full / nv`` (twice as many
                rows as parameters).
            tolerance: Relative rank tolerance, in (0, 1).
            seed: Seed of the random states, an integer >= 0.

        Raises:
            InvalidArgument: A wrong argument, or a regressor with no non-zero column.
        """
        if not isinstance(regressor, FullRegressor):
            raise InvalidArgument(
                "regressor", "an adaptive_interaction.Regressor", type(regressor).__name__
            )
        nv, n_full = regressor.model.nv, regressor.n_full_params
        minimum = math.ceil(2 * n_full / nv)
        samples = _integer("samples", samples, minimum, f"an integer >= {minimum} (2 n_full / nv)")
        seed = _integer("seed", seed, 0, "an integer >= 0")
        tolerance = _fraction("tolerance", tolerance)
        W, scale = _scaled_columns(
            _stacked_regressor(regressor, samples, np.random.default_rng(seed)), tolerance
        )
        R, pivots = scipy.linalg.qr(W, mode="r", pivoting=True)
        diagonal = np.abs(np.diag(R))
        diagonal = diagonal / diagonal[0]
        rank = int(np.count_nonzero(diagonal > tolerance))

        base = _first_independent(W, tolerance)
        if base.size != rank:
            base = np.sort(pivots[:rank])
        dependent = np.setdiff1d(np.arange(n_full), base)

        # K = R₁₁⁻¹ R₁₂ from the QR of [W_b  W_d] (no pivoting: W_b has full rank).
        R = scipy.linalg.qr(W[:, np.concatenate([base, dependent])], mode="r")[0]
        K_scaled = scipy.linalg.solve_triangular(R[:rank, :rank], R[:rank, rank:])
        residual = (
            float(np.max(np.linalg.norm(W[:, base] @ K_scaled - W[:, dependent], axis=0)))
            if dependent.size
            else 0.0
        )
        # Unscaled: W = Y D⁻¹, so Y_d = Y_b D_b⁻¹ K_s D_d.
        K = K_scaled * (scale[dependent][None, :] / scale[base][:, None])
        E = np.zeros((rank, n_full))
        E[np.arange(rank), base] = 1.0
        E[:, dependent] = K
        full_names = tuple(regressor.full_parameter_names)
        names = tuple(
            _combination_name(
                full_names,
                int(b),
                np.where(np.abs(K_scaled[i]) > NAME_THRESHOLD, K[i], 0.0),
                dependent,
            )
            for i, b in enumerate(base)
        )
        return cls(
            full_names=full_names,
            indices=_frozen(base.astype(np.intp)),
            dependent=_frozen(dependent.astype(np.intp)),
            coefficients=_frozen(K),
            matrix=_frozen(E),
            names=names,
            tolerance=tolerance,
            samples=samples,
            seed=seed,
            qr_diagonal=_frozen(diagonal),
            residual=residual,
        )

    # ------------------------------------------------------------------ maps
    def project(self, parameters: ArrayLike) -> FloatArray:
        """``β = E π = π_b + K π_d``, shape (n_base,), from ``π``, shape (n_full,)."""
        theta = vector("parameters", parameters, self.n_full)
        result: FloatArray = theta[self.indices] + self.coefficients @ theta[self.dependent]
        return result

    def lift(self, base_parameters: ArrayLike, reference: ArrayLike | None = None) -> FloatArray:
        """A full vector ``π`` with ``E π = β`` that equals ``reference`` on the dependent
        columns: ``π_d = reference_d``, ``π_b = β − K reference_d``.

        Any such ``π`` gives the same torque ``Y π = Y_b β``; ``reference`` (default zero)
        picks one, e.g. the URDF's parameters so that only the identifiable combinations
        move away from them.

        Args:
            base_parameters: ``β``, shape (n_base,).
            reference: ``π_ref``, shape (n_full,); default zeros.

        Returns:
            ``π``, shape (n_full,).
        """
        beta = vector("base_parameters", base_parameters, self.n_base)
        theta = (
            np.zeros(self.n_full)
            if reference is None
            else vector("reference", reference, self.n_full).copy()
        )
        theta[self.indices] = beta - self.coefficients @ theta[self.dependent]
        return theta

    def select(self, regressor_matrix: ArrayLike, out: FloatArray | None = None) -> FloatArray:
        """The base columns ``Y_b`` of a full regressor ``Y``, shape (..., n_base).

        Args:
            regressor_matrix: ``Y``, shape (..., n_full).
            out: Optional float64 array of shape (..., n_base) to write into.
        """
        try:
            Y = np.asarray(regressor_matrix, dtype=np.float64)
        except (TypeError, ValueError) as error:
            raise InvalidArgument(
                "regressor_matrix", "a real array", type(regressor_matrix).__name__
            ) from error
        if Y.ndim == 0 or Y.shape[-1] != self.n_full:
            raise InvalidArgument(
                "regressor_matrix",
                f"an array whose last axis has length {self.n_full}",
                f"shape {Y.shape}",
            )
        shape = (*Y.shape[:-1], self.n_base)
        if out is not None and (
            not isinstance(out, np.ndarray) or out.shape != shape or out.dtype != np.float64
        ):
            raise InvalidArgument("out", f"a float64 array of shape {shape}", repr(type(out)))
        result: FloatArray = Y.take(self.indices, axis=-1, out=out, mode="clip")
        return result


# ---------------------------------------------------------------------- helpers
def _scaled_columns(W: FloatArray, tolerance: float) -> tuple[FloatArray, FloatArray]:
    """``W``'s columns scaled to unit norm, and their norms (the scale); a column below
    ``tolerance`` times the largest is zeroed, not blown up into a spurious one."""
    norms = np.linalg.norm(W, axis=0)
    largest = float(norms.max())
    if largest == 0.0 or not np.isfinite(largest):
        raise InvalidArgument("regressor", "a regressor with a non-zero column", "none")
    nonzero = norms > tolerance * largest
    scale = np.where(nonzero, norms, 1.0)
    return np.where(nonzero, W / scale, 0.0), scale


def _fraction(name: str, value: Any) -> float:
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, float, np.integer, np.floating))
        or not 0.0 < float(value) < 1.0
    ):
        raise InvalidArgument(name, "a number in (0, 1)", repr(value))
    return float(value)


def _integer(name: str, value: Any, minimum: int, expected: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise InvalidArgument(name, expected, repr(value))
    return int(value)


def _frozen(array: np.ndarray) -> Any:
    array = np.ascontiguousarray(array)
    array.setflags(write=False)
    return array


def random_configuration(model: pin.Model, rng: np.random.Generator) -> FloatArray:
    """A configuration uniform within the joint limits where they are set, else within
    ``[−π, π]``; joints whose configuration is not their tangent (continuous joints stored
    as ``cos, sin``, spherical, free-flyer) move by a uniform ``[−π, π]`` tangent vector from
    neutral (``pin.integrate``). Seeded by ``rng`` only (``pin.randomConfiguration`` draws
    from Pinocchio's global generator)."""
    q = np.array(pin.integrate(model, pin.neutral(model), rng.uniform(-np.pi, np.pi, model.nv)))
    lower, upper = model.lowerPositionLimit, model.upperPositionLimit
    for joint in model.joints[1:]:
        if joint.nq == joint.nv:
            rows = slice(joint.idx_q, joint.idx_q + joint.nq)
            # Pinocchio marks "no limit" by ±inf or by ±max float (a model built in code).
            limited = (np.abs(lower[rows]) < 1e6) & (np.abs(upper[rows]) < 1e6)
            low = np.where(limited, lower[rows], -np.pi)
            high = np.where(limited, upper[rows], np.pi)
            q[rows] = rng.uniform(low, high)
    return q


def _stacked_regressor(
    regressor: FullRegressor, samples: int, rng: np.random.Generator
) -> FloatArray:
    model = regressor.model
    nv = model.nv
    W = np.zeros((samples, nv, regressor.n_full_params))
    for k in range(samples):
        q = random_configuration(model, rng)
        dq, dq_r, ddq_r = rng.standard_normal((3, nv))
        regressor.evaluate_full(q, dq, dq_r, ddq_r, W[k])
    if not np.all(np.isfinite(W)):
        raise InvalidArgument("regressor", "finite regressor values", "NaN or infinity")
    return W.reshape(samples * nv, -1)


def _first_independent(W: FloatArray, tolerance: float) -> IndexArray:
    """Columns of unit-scaled ``W`` (zero columns allowed) that are not within
    ``tolerance`` of the span of the chosen columns before them (Gram–Schmidt, twice)."""
    chosen: list[int] = []
    basis = np.zeros((W.shape[0], W.shape[1]))
    for j in range(W.shape[1]):
        column = W[:, j].copy()
        Q = basis[:, : len(chosen)]
        for _ in range(2):
            column -= Q @ (Q.T @ column)
        norm = float(np.linalg.norm(column))
        if norm > tolerance:
            basis[:, len(chosen)] = column / norm
            chosen.append(j)
    return np.asarray(chosen, dtype=np.intp)


def _combination_name(
    names: tuple[str, ...], base: int, coefficients: FloatArray, dependent: IndexArray
) -> str:
    """``"link2.Izz + 0.25 link3.m - link3.mcz"``: the base name, then every dependent
    parameter with a non-zero coefficient (6 significant digits, a unit one unwritten)."""
    text = names[base]
    for coefficient, index in zip(coefficients, dependent, strict=True):
        if coefficient == 0.0:
            continue
        magnitude = f"{abs(coefficient):.6g}"
        term = names[index] if magnitude == "1" else f"{magnitude} {names[index]}"
        text += f" {'-' if coefficient < 0 else '+'} {term}"
    return text
