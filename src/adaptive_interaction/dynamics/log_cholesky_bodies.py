"""The per-body arithmetic of the log-Cholesky map, all bodies at once.

Used by :class:`~adaptive_interaction.dynamics.log_cholesky.LogCholeskyMap`.

With ``U(θ_b)`` the upper-triangular factor of the module docstring there, ``π_b = L(U Uᵀ)``
is quadratic in the ten entries ``u`` of ``U`` (``L`` the linear map from a pseudo-inertia
to the dynamic parameters)::

    π_b,k = uᵀ Q_k u,        ∂π_b/∂u = 2 Q_k u,        ∂π_b/∂α = 2 π_b,

so ``π`` and the pullback ``(∂π/∂θ)ᵀ g`` of all bodies are a few batched products with the
constant matrices :data:`QUADRATIC_FORMS` and :data:`STEP_MATRIX` (:class:`BodyBatch`).
"""

from __future__ import annotations

import numpy as np

from .._validation import FloatArray
from .physical import _pseudo_inertias

# Per body, the work buffer ``V`` (16 columns) holds
#     [s12, s23, s13, t1, t2, t3, 1, e^d1, e^d2, e^d3, 1, 1, 1, 1, 1, 1]
# and ``E = e^α V``. Its first ten columns ``u = E[:10]`` are the entries of ``U`` at
# ``U_POSITIONS``; the last nine ``E[7:]`` are ``∂u/∂θ_b[1:]`` (``∂u/∂d_i = u_i``,
# ``∂u/∂(s, t) = e^α``), in the order of ``θ_b[1:] = [d1, d2, d3, s12, s23, s13, t1, t2, t3]``.
U_POSITIONS = ((0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3), (3, 3), (0, 0), (1, 1), (2, 2))
#: Index in ``u`` of the entry driven by each of ``θ_b[1:]``.
U_OF_COORDINATE = (7, 8, 9, 0, 1, 2, 3, 4, 5)


def _dynamic_from_moment(S: FloatArray) -> FloatArray:
    """Dynamic parameters of a pseudo-inertia ``S`` (Ī = tr(Σ) 1 − Σ): a linear map."""
    return np.array(
        [
            S[3, 3],
            S[0, 3],
            S[1, 3],
            S[2, 3],
            S[1, 1] + S[2, 2],
            -S[0, 1],
            S[0, 0] + S[2, 2],
            -S[0, 2],
            -S[1, 2],
            S[0, 0] + S[1, 1],
        ]
    )


def _quadratic_forms() -> FloatArray:
    """``Q[a, b, k]`` with ``π_b,k = Σ_ab Q[a, b, k] u_a u_b`` (symmetric in ``a, b``).

    ``J = U Uᵀ`` is quadratic in the entries of ``U``: ``U = Σ_a u_a E_a`` with ``E_a`` the
    unit matrix at ``U_POSITIONS[a]``, so ``π_k = Σ_ab u_a u_b L_k(E_a E_bᵀ)`` with ``L`` the
    linear map :func:`_dynamic_from_moment`; ``Q`` is its symmetric part.
    """
    Q = np.zeros((10, 10, 10))
    for a, (row_a, col_a) in enumerate(U_POSITIONS):
        for b, (row_b, col_b) in enumerate(U_POSITIONS):
            if col_a == col_b:
                E = np.zeros((4, 4))
                E[row_a, row_b] = 1.0
                Q[a, b] += 0.5 * _dynamic_from_moment(E + E.T)
    return Q


def _step_matrix(Q: FloatArray) -> FloatArray:
    """Matrix ``B`` (200, 29) of the combined step: ``[u ⊗ u, g ⊗ u] B = [π, ∂π/∂u ᵀg, 2π]``.

    Rows: ``a * 10 + b`` multiplies ``u_a u_b``, ``100 + k * 10 + b`` multiplies
    ``g_k u_b``. Columns: ``π_k`` (10), then ``Σ_k g_k ∂π_k/∂u_c = Σ_k g_k 2 Σ_b Q[c, b, k] u_b``
    for ``c`` in ``U_OF_COORDINATE`` (9), then ``2 π_k = ∂π_k/∂α`` (10).
    """
    B = np.zeros((200, 29))
    B[:100, :10] = Q.reshape(100, 10)
    for j, c in enumerate(U_OF_COORDINATE):
        B[100:, 10 + j] = 2.0 * Q[c].T.reshape(100)  # [k, b] ← Q[c, b, k]
    B[:100, 19:] = 2.0 * Q.reshape(100, 10)
    return B


_Q3 = _quadratic_forms()
#: How many arrays :class:`BodyBatch` keeps the block views of (the control step passes five).
KEPT_ARRAYS = 8
#: ``Q`` of :func:`_quadratic_forms` as (100, 10): ``π_b = (u ⊗ u) Q``.
QUADRATIC_FORMS = np.ascontiguousarray(_Q3.reshape(100, 10))
#: ``B`` of :func:`_step_matrix`, column-major (a faster BLAS path for ``(n, 200) @ B``).
STEP_MATRIX = np.asfortranarray(_step_matrix(_Q3))
#: The block of ``B`` that gives ``(∂π/∂u)ᵀ g`` from ``g ⊗ u`` alone, (100, 9).
PULLBACK_MATRIX = np.asfortranarray(STEP_MATRIX[100:, 10:19])


def cholesky_coordinates(blocks: FloatArray, out: FloatArray) -> None:
    """Log-Cholesky coordinates of physical bodies: ``blocks`` (n, 10) ``π_b`` → ``out`` (n, 10).

    Per body, ``J = U Uᵀ`` is factored with ``U`` upper triangular (a Cholesky
    factorisation of the row- and column-reversed ``J``), then ``α = log U₃₃``,
    ``d_i = log(U_ii / U₃₃)``, ``s_ij = U_ij / U₃₃``, ``t = U_{:3,3} / U₃₃``. Every ``J``
    must be positive definite.
    """
    J = _pseudo_inertias(blocks)
    U = np.linalg.cholesky(J[:, ::-1, ::-1])[:, ::-1, ::-1]
    scale = U[:, 3, 3]
    out[:, 0] = np.log(scale)
    for j, c in enumerate(U_OF_COORDINATE):
        row, col = U_POSITIONS[c]
        out[:, 1 + j] = U[:, row, col] / scale
    np.log(out[:, 1:4], out=out[:, 1:4])


class BodyBatch:
    """The inertial part of the map for all ``n`` bodies at once, on preallocated buffers.

    Per body, ``V`` (16 columns) and ``E = e^α V`` are laid out as in the comment above
    ``U_POSITIONS``; ``u = E[:10]`` are the entries of ``U`` and ``E[7:] = ∂u/∂θ_b[1:]``.
    The methods read ``θ[:10 n]`` and write ``π[:10 n]`` (and the pullback's ``[:10 n]``).
    """

    def __init__(self, n: int) -> None:
        self._n_inertial = 10 * n
        self._kept: dict[int, tuple[FloatArray, tuple[FloatArray, ...]]] = {}
        v = np.zeros((n, 16))  # V of the comment above U_POSITIONS
        v[:, 6] = 1.0
        v[:, 10:] = 1.0
        self._exp_alpha = np.empty((n, 1))
        # Slot 0: E = e^α V (u = E[:, 0, :10]); slot 1: the gradient block g_b.
        stack = np.zeros((n, 2, 16))
        outer = np.empty((n, 2, 10, 10))  # [u ⊗ u, g ⊗ u]
        self._combined = np.empty((n, 29))  # [π, (∂π/∂u)ᵀ g, 2π] per body
        self._product = np.empty((n, 10))
        # Views made once (each slicing costs ~0.2 µs on the per-step path).
        self._v, self._v_st, self._v_exp_d = v, v[:, :6], v[:, 7:10]
        self._e, self._u, self._du = stack[:, 0], stack[:, 0, :10], stack[:, 0, 7:]
        self._stack_left, self._stack_gradient = stack[:, :, :10, None], stack[:, 1, :10]
        self._u_right, self._u_left = self._u[:, None, None, :], self._u[:, :, None]
        self._outer, self._outer_flat = outer, outer.reshape(-1, 200)
        self._outer_u = np.empty((n, 10, 10))  # u ⊗ u alone, for parameters()
        self._outer_g = outer[:, 1]  # g ⊗ u alone, for pullback()
        self._outer_g_flat = self._outer_g.reshape(-1, 100)
        self._u_top = self._u[:, None, :]
        self._outer_u_flat = self._outer_u.reshape(-1, 100)
        combined = self._combined
        self._combined_pi, self._combined_du, self._combined_2pi = (
            combined[:, :10],
            combined[:, 10:19],
            combined[:, 19:],
        )

    def _blocks(self, array: FloatArray) -> tuple[FloatArray, ...]:
        """Views of a (p,) array's body blocks ``B = array[:10 n]`` as (n, 10): ``B``,
        ``B[:, 1:4]``, ``B[:, 4:]``, ``B[:, :1]``, ``B[:, 1:]``, ``B[:, 0]``, ``B[:, :, None]``.

        Made once per array and kept (a slice costs ~0.2 µs; the control step passes the
        same few buffers every step), for at most :data:`KEPT_ARRAYS` arrays at a time.
        """
        kept = self._kept.get(id(array))
        if kept is not None and kept[0] is array:
            return kept[1]
        if len(self._kept) >= KEPT_ARRAYS:
            self._kept.clear()
        B = array[: self._n_inertial].reshape(-1, 10)
        views = (B, B[:, 1:4], B[:, 4:], B[:, :1], B[:, 1:], B[:, 0], B[:, :, None])
        self._kept[id(array)] = (array, views)
        return views

    def _load(self, theta: FloatArray) -> FloatArray:
        """Fill ``E = e^α V`` from the inertial coordinates; return ``u``, shape (n_bodies, 10)."""
        _, d, st, alpha, *_ = self._blocks(theta)
        np.exp(d, out=self._v_exp_d)
        self._v_st[...] = st
        np.exp(alpha, out=self._exp_alpha)
        np.multiply(self._v, self._exp_alpha, out=self._e)
        return self._u

    def parameters(self, theta: FloatArray, out: FloatArray) -> None:
        """``π_b,k = uᵀ Q_k u`` per body into ``out[:10 n]`` (one outer product, one matmul)."""
        self._load(theta)
        np.multiply(self._u_left, self._u_right[:, 0], out=self._outer_u)
        np.matmul(self._outer_u_flat, QUADRATIC_FORMS, out=self._blocks(out)[0])

    def step(
        self,
        theta: FloatArray,
        gradient: FloatArray,
        parameters_out: FloatArray,
        pullback_out: FloatArray,
    ) -> None:
        """``π_b`` and ``(∂π_b/∂θ_b)ᵀ g_b`` per body (see
        :meth:`~adaptive_interaction.dynamics.log_cholesky.LogCholeskyMap.write_step`)."""
        n = self._n_inertial
        self._load(theta)
        self._stack_gradient[...] = gradient[:n].reshape(-1, 10)
        np.multiply(self._stack_left, self._u_right, out=self._outer)
        np.matmul(self._outer_flat, STEP_MATRIX, out=self._combined)
        parameters_out[:n].reshape(-1, 10)[...] = self._combined_pi
        result = pullback_out[:n].reshape(-1, 10)
        np.multiply(self._combined_du, self._du, out=result[:, 1:])
        np.multiply(self._stack_gradient, self._combined_2pi, out=self._product)
        np.add.reduce(self._product, axis=1, out=result[:, 0])

    def pullback(
        self,
        theta: FloatArray,
        parameters: FloatArray,
        gradient: FloatArray,
        pullback_out: FloatArray,
        loaded: bool = False,
    ) -> None:
        """``(∂π_b/∂θ_b)ᵀ g_b`` per body given ``π(θ)`` (``parameters``, e.g. kept from the
        last :meth:`parameters`): the products of :meth:`step` without ``u ⊗ u``, since
        ``∂π_b/∂α = 2 π_b``. ``loaded``: the last call was :meth:`parameters` of this same
        ``θ``, whose ``u`` and ``∂u/∂θ`` are still in the buffers (not loaded again)."""
        if not loaded:
            self._load(theta)
        G, *_, G_column = self._blocks(gradient)
        np.multiply(G_column, self._u_top, out=self._outer_g)
        np.matmul(self._outer_g_flat, PULLBACK_MATRIX, out=self._combined_du)
        *_, result_rest, result_alpha, _ = self._blocks(pullback_out)
        np.multiply(self._combined_du, self._du, out=result_rest)
        np.multiply(G, self._blocks(parameters)[0], out=self._product)
        np.add.reduce(self._product, axis=1, out=result_alpha)
        result_alpha *= 2.0
