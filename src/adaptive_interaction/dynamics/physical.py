"""Physical consistency of the parameter vector and a smooth parametrisation that keeps it.

A body's ten dynamic parameters ``π_b = [m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]``
(:meth:`pinocchio.Inertia.toDynamicParameters`: mass [kg], first moment ``h = m c``
[kg m], rotational inertia ``Ī`` about the joint-frame origin [kg m²]) are those of some
mass distribution if and only if its *pseudo-inertia* (Wensing, Kim & Slotine, "Linear
matrix inequalities for physically consistent inertial parameter identification: a
statistical perspective on the mass distribution", IEEE RA-L 3(1):60–67, 2018; arXiv
2017)::

    J(π_b) = ∫ [x; 1] [x; 1]ᵀ dm = [[Σ, h], [hᵀ, m]],    Σ = ½ tr(Ī) 1₃ − Ī,

is positive semi-definite. This module asks for the strict ``J ≻ 0`` (which excludes
only degenerate bodies: point masses, rods, plates), the set the log-Cholesky map
covers. By the Schur complement ``J ≻ 0`` is ``m > 0`` together with
``Σ − h hᵀ / m ≻ 0``, i.e. the principal moments ``I₁, I₂, I₃`` of the inertia about the
centre of mass satisfy the triangle inequalities strictly (``I_i + I_j > I_k``).

The log-Cholesky parametrisation (Rucker & Wensing, "Smooth parameterization of rigid-body
inertia", IEEE RA-L 7(2):2771–2778, 2022) writes ``J = U Uᵀ`` with ``U`` upper triangular::

    U = e^α [[e^d₁, s₁₂, s₁₃, t₁],
             [0,    e^d₂, s₂₃, t₂],
             [0,    0,    e^d₃, t₃],
             [0,    0,    0,    1 ]],

so every ``θ_b = [α, d₁, d₂, d₃, s₁₂, s₂₃, s₁₃, t₁, t₂, t₃] ∈ ℝ¹⁰`` (Pinocchio's order,
:class:`pinocchio.LogCholeskyParameters`) gives a physical body and every physical body has
exactly one ``θ_b``. Here ``m = e^{2α}``, ``c = t``. The map is smooth, so an adaptation law
written in ``θ`` can never leave the physical set.

The friction and armature entries of ``π`` (names ending in ``.fv``, ``.Ia``, ``.fc``) must
be ``>= 0``. :class:`LogCholeskyMap` maps them by ``π_i = e^{θ_i}`` (``nonnegative="log"``,
the default: smooth, always > 0, cannot represent an exact 0) or by the projection
``π_i = max(θ_i, 0)`` (``nonnegative="clip"``: represents 0, for URDFs whose damping or
armature is zero; the caller keeps ``θ_i >= 0`` with :meth:`LogCholeskyMap.project`).
Any other non-inertial entry is left unconstrained (``π_i = θ_i``).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import FloatArray, _describe, output_buffer, positive_scalar, vector
from ..errors import InvalidArgument, NonFiniteValue
from .regressor import Regressor

__all__ = [
    "NONNEGATIVE_SUFFIXES",
    "LogCholeskyMap",
    "NonPhysicalParameters",
    "is_physical",
    "nonnegative_indices",
    "physical_margin",
    "physical_violations",
    "pseudo_inertia",
]

#: Suffixes of the parameter names that must be >= 0 (viscous friction, armature, Coulomb).
NONNEGATIVE_SUFFIXES: tuple[str, ...] = ("fv", "Ia", "fc")

NonnegativeMap = Literal["log", "clip"]


class NonPhysicalParameters(InvalidArgument):
    """A parameter vector is not physically consistent.

    Attributes:
        violations: One message per offending body or entry (see :func:`physical_violations`).
    """

    def __init__(self, argument: str, violations: list[str]) -> None:
        self.violations = tuple(violations)
        super().__init__(
            argument,
            "physically consistent parameters (positive-definite pseudo-inertia per body, "
            "friction and armature >= 0)",
            "; ".join(violations),
        )


# ---------------------------------------------------------------------------- validity
def _pseudo_inertias(blocks: FloatArray) -> FloatArray:
    """Pseudo-inertias of a stack of dynamic-parameter blocks, (n, 10) -> (n, 4, 4)."""
    m, h = blocks[:, 0], blocks[:, 1:4]
    ixx, ixy, iyy, ixz, iyz, izz = (blocks[:, k] for k in range(4, 10))
    half_trace = 0.5 * (ixx + iyy + izz)
    J = np.empty((blocks.shape[0], 4, 4))
    J[:, 0, 0] = half_trace - ixx
    J[:, 1, 1] = half_trace - iyy
    J[:, 2, 2] = half_trace - izz
    J[:, 0, 1] = J[:, 1, 0] = -ixy
    J[:, 0, 2] = J[:, 2, 0] = -ixz
    J[:, 1, 2] = J[:, 2, 1] = -iyz
    J[:, :3, 3] = h
    J[:, 3, :3] = h
    J[:, 3, 3] = m
    return J


def pseudo_inertia(block: ArrayLike) -> FloatArray:
    """Pseudo-inertia ``J = [[½ tr(Ī) 1₃ − Ī, h], [hᵀ, m]]`` of one body (Wensing et al. 2017).

    Args:
        block: Dynamic parameters ``[m, hx, hy, hz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]``, shape
            (10,): mass [kg], first moment ``h = m c`` [kg m], inertia about the frame
            origin [kg m²].

    Returns:
        ``J``, shape (4, 4), symmetric; the upper-left block is ``∫ x xᵀ dm`` [kg m²], the
        last column ``[h; m]``. Equals ``pin.PseudoInertia.FromDynamicParameters(block)
        .toMatrix()``.
    """
    return _pseudo_inertias(vector("block", block, 10)[None, :])[0]


def is_physical(block: ArrayLike, tolerance: float = 0.0) -> bool:
    """Whether one body's parameters are physically consistent: ``λ_min(J) > tolerance``.

    ``J ≻ 0`` ⇔ ``m > 0`` and the principal moments about the centre of mass satisfy the
    triangle inequalities strictly (Wensing et al. 2017). A point mass or a body with zero
    thickness (``J`` singular) is *not* physical in this strict sense.

    Args:
        block: Dynamic parameters of the body, shape (10,) (see :func:`pseudo_inertia`).
        tolerance: Required margin on the smallest eigenvalue of ``J``, >= 0 (same units
            as the entries of ``J``: [kg m²] for the moment block, [kg] for the mass).
    """
    tolerance = positive_scalar("tolerance", tolerance, allow_zero=True)
    return bool(np.linalg.eigvalsh(pseudo_inertia(block))[0] > tolerance)


def _checked_regressor(regressor: object) -> Regressor:
    if not isinstance(regressor, Regressor):
        raise InvalidArgument(
            "regressor", "an adaptive_interaction.Regressor", _describe(regressor)
        )
    return regressor


def _body_names(regressor: Regressor) -> tuple[str, ...]:
    names = regressor.parameter_names
    return tuple(names[10 * b].rsplit(".", 1)[0] for b in range(regressor.n_inertial // 10))


def nonnegative_indices(regressor: Regressor) -> np.ndarray:
    """Indices in ``π`` of the entries that must be >= 0 (names ending in ``.fv .Ia .fc``)."""
    regressor = _checked_regressor(regressor)
    names = regressor.parameter_names
    return np.array(
        [
            i
            for i in range(regressor.n_inertial, regressor.n_params)
            if names[i].rsplit(".", 1)[-1] in NONNEGATIVE_SUFFIXES
        ],
        dtype=np.intp,
    )


def physical_margin(regressor: Regressor, parameters: ArrayLike) -> FloatArray:
    """Smallest eigenvalue of each body's pseudo-inertia, shape (n_bodies,).

    Positive means physical, zero or negative means not (Wensing et al. 2017). Only the
    inertial blocks are measured; the friction and armature entries are their own margin
    (``parameters[nonnegative_indices(regressor)]`` must be >= 0), and
    :func:`physical_violations` reports both.

    Args:
        regressor: The regressor that defines the layout of ``parameters``.
        parameters: ``π``, shape (n_params,).

    Returns:
        ``λ_min(J_b)`` per moving body, in the units of ``J`` ([kg m²] for realistic links,
        whose smallest eigenvalue lies in the moment block).
    """
    regressor = _checked_regressor(regressor)
    pi = vector("parameters", parameters, regressor.n_params)
    blocks = pi[: regressor.n_inertial].reshape(-1, 10)
    return np.asarray(np.linalg.eigvalsh(_pseudo_inertias(blocks))[:, 0], dtype=np.float64)


def _body_diagnosis(name: str, block: FloatArray, margin: float) -> str:
    m = float(block[0])
    if not m > 0.0:
        return f"{name}: mass {m:.6g} kg is not > 0"
    c = block[1:4] / m
    inertia_origin = _pseudo_inertias(block[None, :])[0, :3, :3]
    # Σ_c = Σ − m c cᵀ has eigenvalues ½(I_i + I_j − I_k) for the principal moments I.
    sigma_com = inertia_origin - m * np.outer(c, c)
    moments = np.linalg.eigvalsh(np.trace(sigma_com) * np.eye(3) - sigma_com)
    return (
        f"{name}: pseudo-inertia not positive definite (smallest eigenvalue {margin:.3g}); "
        f"principal moments about the centre of mass {np.array2string(moments, precision=4)} "
        f"kg m² violate I1 + I2 > I3"
    )


def physical_violations(
    regressor: Regressor, parameters: ArrayLike, tolerance: float = 0.0
) -> list[str]:
    """Human-readable list of what is not physical in ``π`` (empty when all is well).

    A body is reported when ``λ_min(J_b) <= tolerance`` (with the reason: non-positive
    mass, or principal moments about the centre of mass violating the triangle
    inequality); a friction or armature entry when it is negative.

    Args:
        regressor: The regressor that defines the layout of ``parameters``.
        parameters: ``π``, shape (n_params,).
        tolerance: Margin on ``λ_min(J_b)``, >= 0 (see :func:`is_physical`).

    Returns:
        Messages such as ``"link3: mass -1 kg is not > 0"`` or ``"joint2.fv = -0.1 < 0"``.
    """
    regressor = _checked_regressor(regressor)
    tolerance = positive_scalar("tolerance", tolerance, allow_zero=True)
    pi = vector("parameters", parameters, regressor.n_params)
    margins = physical_margin(regressor, pi)
    messages = [
        _body_diagnosis(name, pi[10 * b : 10 * b + 10], float(margins[b]))
        for b, name in enumerate(_body_names(regressor))
        if not margins[b] > tolerance
    ]
    names = regressor.parameter_names
    messages.extend(
        f"{names[i]} = {pi[i]:.6g} < 0" for i in nonnegative_indices(regressor) if pi[i] < 0.0
    )
    return messages


# ---------------------------------------------------------------------- log-Cholesky map
# Per body, the work buffer ``V`` (16 columns) holds
#     [s12, s23, s13, t1, t2, t3, 1, e^d1, e^d2, e^d3, 1, 1, 1, 1, 1, 1]
# and ``E = e^α V``. Its first ten columns ``u = E[:10]`` are the entries of ``U`` at
# ``_U_POSITIONS``; the last nine ``E[7:]`` are ``∂u/∂θ_b[1:]`` (``∂u/∂d_i = u_i``,
# ``∂u/∂(s, t) = e^α``), in the order of ``θ_b[1:] = [d1, d2, d3, s12, s23, s13, t1, t2, t3]``.
_U_POSITIONS = ((0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3), (3, 3), (0, 0), (1, 1), (2, 2))
#: Index in ``u`` of the entry driven by each of ``θ_b[1:]``.
_U_OF_COORDINATE = (7, 8, 9, 0, 1, 2, 3, 4, 5)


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
    unit matrix at ``_U_POSITIONS[a]``, so ``π_k = Σ_ab u_a u_b L_k(E_a E_bᵀ)`` with ``L`` the
    linear map :func:`_dynamic_from_moment`; ``Q`` is its symmetric part.
    """
    Q = np.zeros((10, 10, 10))
    for a, (row_a, col_a) in enumerate(_U_POSITIONS):
        for b, (row_b, col_b) in enumerate(_U_POSITIONS):
            if col_a == col_b:
                E = np.zeros((4, 4))
                E[row_a, row_b] = 1.0
                Q[a, b] += 0.5 * _dynamic_from_moment(E + E.T)
    return Q


def _step_matrix(Q: FloatArray) -> FloatArray:
    """Matrix ``B`` (200, 29) of the combined step: ``[u ⊗ u, g ⊗ u] B = [π, ∂π/∂u ᵀg, 2π]``.

    Rows: ``a * 10 + b`` multiplies ``u_a u_b``, ``100 + k * 10 + b`` multiplies
    ``g_k u_b``. Columns: ``π_k`` (10), then ``Σ_k g_k ∂π_k/∂u_c = Σ_k g_k 2 Σ_b Q[c, b, k] u_b``
    for ``c`` in ``_U_OF_COORDINATE`` (9), then ``2 π_k = ∂π_k/∂α`` (10).
    """
    B = np.zeros((200, 29))
    B[:100, :10] = Q.reshape(100, 10)
    for j, c in enumerate(_U_OF_COORDINATE):
        B[100:, 10 + j] = 2.0 * Q[c].T.reshape(100)  # [k, b] ← Q[c, b, k]
    B[:100, 19:] = 2.0 * Q.reshape(100, 10)
    return B


_Q3 = _quadratic_forms()
_Q = np.ascontiguousarray(_Q3.reshape(100, 10))
_B = np.asfortranarray(_step_matrix(_Q3))  # column-major: faster BLAS path for (n, 200) @ B


class LogCholeskyMap:
    """Smooth map ``θ ↦ π(θ)`` onto the physical parameters (Rucker & Wensing 2022).

    ``θ`` has the layout of ``π`` (``n_params`` entries): per moving body the ten
    log-Cholesky coordinates ``[α, d₁, d₂, d₃, s₁₂, s₂₃, s₁₃, t₁, t₂, t₃]`` (Pinocchio's
    order; ``m = e^{2α}`` [kg], centre of mass ``t`` [m], ``e^{d_i}``, ``s_ij`` the Cholesky
    factor of the second moment about the centre of mass divided by ``m`` [m]), then one
    coordinate per non-inertial entry: ``π_i = e^{θ_i}`` for friction and armature with
    ``nonnegative="log"``, ``π_i = max(θ_i, 0)`` with ``"clip"``, ``π_i = θ_i`` for any
    other entry. The Jacobian ``∂π/∂θ`` is block diagonal (10 × 10 per body, diagonal
    elsewhere).

    The per-step methods (:meth:`to_parameters`, :meth:`pullback`,
    :meth:`parameters_and_pullback` and their unchecked ``write_*`` variants) evaluate all
    bodies at once with a few NumPy calls on preallocated buffers (no per-body Python
    loop); given ``out`` arrays, the unchecked variants allocate only array views. A control
    step that needs both ``π(θ)`` and ``(∂π/∂θ)ᵀ Yᵀσ`` should call :meth:`write_step`, which
    shares the work of the two.

    Args:
        regressor: The regressor that defines the parameter layout.
        nonnegative: Map of the friction / armature entries, ``"log"`` (default) or
            ``"clip"`` (see the module docstring).

    Attributes:
        regressor: The regressor.
        n_params: Length of ``π`` and ``θ``.
        n_bodies: Number of moving bodies (10-parameter blocks).
        body_names: Name of each body, as in the parameter names.
        nonnegative: ``"log"`` or ``"clip"``.
        nonnegative_indices: Indices of the friction / armature entries.
    """

    def __init__(self, regressor: Regressor, *, nonnegative: NonnegativeMap = "log") -> None:
        self.regressor = _checked_regressor(regressor)
        if nonnegative not in ("log", "clip"):
            raise InvalidArgument("nonnegative", "'log' or 'clip'", repr(nonnegative))
        self.nonnegative: NonnegativeMap = nonnegative
        self.n_params: int = regressor.n_params
        self._n_inertial = regressor.n_inertial
        self.n_bodies: int = self._n_inertial // 10
        self.body_names = _body_names(regressor)
        self.nonnegative_indices = nonnegative_indices(regressor)
        # Runs of consecutive non-inertial entries with the same kind (usually one run).
        constrained = np.zeros(self.n_params, dtype=bool)
        constrained[self.nonnegative_indices] = True
        self._runs: list[tuple[slice, bool]] = []
        start = self._n_inertial
        for i in range(self._n_inertial + 1, self.n_params + 1):
            if i == self.n_params or constrained[i] != constrained[start]:
                self._runs.append((slice(start, i), bool(constrained[start])))
                start = i
        n = self.n_bodies
        v = np.zeros((n, 16))  # V of the comment above _U_POSITIONS
        v[:, 6] = 1.0
        v[:, 10:] = 1.0
        self._exp_alpha = np.empty((n, 1))
        # Slot 0: E = e^α V (u = E[:, 0, :10]); slot 1: the gradient block g_b.
        stack = np.zeros((n, 2, 16))
        outer = np.empty((n, 2, 10, 10))  # [u ⊗ u, g ⊗ u]
        self._combined = np.empty((n, 29))  # [π, (∂π/∂u)ᵀ g, 2π] per body
        self._product = np.empty((n, 10))
        self._parameters = np.empty(self.n_params)
        # Views made once (each slicing costs ~0.2 µs on the per-step path).
        self._v, self._v_st, self._v_exp_d = v, v[:, :6], v[:, 7:10]
        self._e, self._u, self._du = stack[:, 0], stack[:, 0, :10], stack[:, 0, 7:]
        self._stack_left, self._stack_gradient = stack[:, :, :10, None], stack[:, 1, :10]
        self._u_right, self._u_left = self._u[:, None, None, :], self._u[:, :, None]
        self._outer, self._outer_flat = outer, outer.reshape(-1, 200)
        self._outer_u = np.empty((n, 10, 10))  # u ⊗ u alone, for write_parameters
        self._outer_u_flat = self._outer_u.reshape(-1, 100)
        combined = self._combined
        self._combined_pi, self._combined_du, self._combined_2pi = (
            combined[:, :10],
            combined[:, 10:19],
            combined[:, 19:],
        )
        self._log_runs = [run for run, c in self._runs if c and nonnegative == "log"]
        self._clip_runs = [run for run, c in self._runs if c and nonnegative == "clip"]
        self._free_runs = [run for run, c in self._runs if not c]
        self._identity_runs = self._clip_runs + self._free_runs

    # ------------------------------------------------------------------ checks
    def _coordinates(self, name: str, value: ArrayLike) -> FloatArray:
        return np.ascontiguousarray(vector(name, value, self.n_params))

    def _out(self, out: FloatArray | None, shape: tuple[int, ...]) -> FloatArray:
        return np.empty(shape) if out is None else output_buffer("out", out, shape)

    # ------------------------------------------------------------------ π → θ
    def to_coordinates(self, parameters: ArrayLike, out: FloatArray | None = None) -> FloatArray:
        """Log-Cholesky coordinates ``θ`` of a physical parameter vector ``π`` (the inverse map).

        Per body, ``J = U Uᵀ`` is factored with ``U`` upper triangular (a Cholesky
        factorisation of the row- and column-reversed ``J``), then ``α = log U₃₃``,
        ``d_i = log(U_ii / U₃₃)``, ``s_ij = U_ij / U₃₃``, ``t = U_{:3,3} / U₃₃``.

        Args:
            parameters: ``π``, shape (n_params,).
            out: Optional C-contiguous float64 (n_params,) array to write into.

        Returns:
            ``θ``, shape (n_params,).

        Raises:
            NonPhysicalParameters: A body's pseudo-inertia is not positive definite, a
                friction / armature entry is negative, or (with ``nonnegative="log"``)
                zero; the message names each offending body or entry.
        """
        pi = self._coordinates("parameters", parameters)
        out = self._out(out, (self.n_params,))
        violations = physical_violations(self.regressor, pi)
        if self.nonnegative == "log":
            names = self.regressor.parameter_names
            violations.extend(
                f"{names[i]} = 0 has no coordinate θ = log(π) (use nonnegative='clip')"
                for i in self.nonnegative_indices
                if pi[i] == 0.0
            )
        if violations:
            raise NonPhysicalParameters("parameters", violations)
        n = self._n_inertial
        J = _pseudo_inertias(pi[:n].reshape(-1, 10))
        U = np.linalg.cholesky(J[:, ::-1, ::-1])[:, ::-1, ::-1]
        scale = U[:, 3, 3]
        theta = out[:n].reshape(-1, 10)
        theta[:, 0] = np.log(scale)
        for j, c in enumerate(_U_OF_COORDINATE):
            row, col = _U_POSITIONS[c]
            theta[:, 1 + j] = U[:, row, col] / scale
        np.log(theta[:, 1:4], out=theta[:, 1:4])
        for run, constrained in self._runs:
            if constrained and self.nonnegative == "log":
                np.log(pi[run], out=out[run])
            else:
                out[run] = pi[run]
        return out

    # ------------------------------------------------------------------ θ → π
    def to_parameters(self, coordinates: ArrayLike, out: FloatArray | None = None) -> FloatArray:
        """Physical parameters ``π(θ)``; every finite ``θ`` gives a physical ``π``.

        Per body ``π_b = L(U Uᵀ)``, with ``U(θ_b)`` of the module docstring and ``L`` the
        linear map from the pseudo-inertia to the dynamic parameters (equal to
        ``pin.LogCholeskyParameters(θ_b).toDynamicParameters()``).

        Args:
            coordinates: ``θ``, shape (n_params,).
            out: Optional C-contiguous float64 (n_params,) array to write into.

        Returns:
            ``π``, shape (n_params,) (mass [kg], first moment [kg m], inertia [kg m²],
            friction [N m s/rad], armature [kg m²], Coulomb friction [N m]).

        Raises:
            NonFiniteValue: ``θ`` is not finite, or so large that ``π`` overflows.
        """
        theta = self._coordinates("coordinates", coordinates)
        out = self._out(out, (self.n_params,))
        self.write_parameters(theta, out)
        if not np.all(np.isfinite(out)):
            raise NonFiniteValue(
                "coordinates", "coordinates whose parameters e^{2α}, e^{θ} are finite", theta
            )
        return out

    def _load(self, theta: FloatArray) -> FloatArray:
        """Fill ``E = e^α V`` from the inertial coordinates; return ``u``, shape (n_bodies, 10)."""
        T = theta[: self._n_inertial].reshape(-1, 10)
        np.exp(T[:, 1:4], out=self._v_exp_d)
        self._v_st[...] = T[:, 4:]
        np.exp(T[:, :1], out=self._exp_alpha)
        np.multiply(self._v, self._exp_alpha, out=self._e)
        return self._u

    def _write_nonnegative(self, theta: FloatArray, out: FloatArray) -> None:
        for run in self._log_runs:
            np.exp(theta[run], out=out[run])
        for run in self._clip_runs:
            np.maximum(theta[run], 0.0, out=out[run])
        for run in self._free_runs:
            out[run] = theta[run]

    def write_parameters(self, theta: FloatArray, out: FloatArray) -> None:
        """:meth:`to_parameters` without input checks.

        ``theta`` and ``out`` must be C-contiguous float64 arrays of shape (n_params,).
        """
        self._load(theta)
        np.multiply(self._u_left, self._u_right[:, 0], out=self._outer_u)
        np.matmul(self._outer_u_flat, _Q, out=out[: self._n_inertial].reshape(-1, 10))
        self._write_nonnegative(theta, out)

    # ------------------------------------------------------------------ Jacobian
    def jacobian_blocks(
        self, coordinates: ArrayLike, out: FloatArray | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """The non-zero blocks of ``∂π/∂θ``: per body (10, 10), then the diagonal.

        The body blocks are Pinocchio's ``LogCholeskyParameters(θ_b).calculateJacobian()``
        (``[i, j] = ∂π_b,i / ∂θ_b,j``). The diagonal of the non-inertial entries is
        ``π_i = e^{θ_i}`` (``"log"``) or 1 (``"clip"``: the derivative on the feasible set
        ``θ_i >= 0`` that :meth:`project` maintains; the projection itself is not
        differentiated), and 1 for unconstrained entries.

        Args:
            coordinates: ``θ``, shape (n_params,).
            out: Optional C-contiguous float64 (n_bodies, 10, 10) array for the blocks.

        Returns:
            ``(blocks, diagonal)``, shapes (n_bodies, 10, 10) and (n_params − 10 n_bodies,).
        """
        theta = self._coordinates("coordinates", coordinates)
        blocks = self._out(out, (self.n_bodies, 10, 10))
        for b in range(self.n_bodies):
            blocks[b] = pin.LogCholeskyParameters(theta[10 * b : 10 * b + 10]).calculateJacobian()
        n = self._n_inertial
        diagonal = np.ones(self.n_params - n)
        for run, constrained in self._runs:
            if constrained and self.nonnegative == "log":
                diagonal[run.start - n : run.stop - n] = np.exp(theta[run])
        return blocks, diagonal

    def jacobian(self, coordinates: ArrayLike, out: FloatArray | None = None) -> FloatArray:
        """``∂π/∂θ``, shape (n_params, n_params), block diagonal (see :meth:`jacobian_blocks`).

        Args:
            coordinates: ``θ``, shape (n_params,).
            out: Optional C-contiguous float64 (n_params, n_params) array to write into.
        """
        blocks, diagonal = self.jacobian_blocks(coordinates)
        out = self._out(out, (self.n_params, self.n_params))
        out[...] = 0.0
        for b in range(self.n_bodies):
            out[10 * b : 10 * b + 10, 10 * b : 10 * b + 10] = blocks[b]
        n = self._n_inertial
        out[range(n, self.n_params), range(n, self.n_params)] = diagonal
        return out

    def pullback(
        self, coordinates: ArrayLike, gradient: ArrayLike, out: FloatArray | None = None
    ) -> FloatArray:
        """``(∂π/∂θ)ᵀ g``: a gradient with respect to ``π`` as one with respect to ``θ``.

        With ``g = Yᵀ σ`` (the free-motion law (8)) this is the adaptation direction in
        log-Cholesky coordinates. Computed per body without forming the Jacobian:
        ``π_b,k = uᵀ Q_k u`` with ``u`` the entries of ``U``, so ``∂/∂u = 2 Σ_k g_k Q_k u``,
        then the chain rule through ``u = e^α [e^{d}, s, t, 1]``.

        Args:
            coordinates: ``θ``, shape (n_params,).
            gradient: ``g = ∂f/∂π``, shape (n_params,).
            out: Optional C-contiguous float64 (n_params,) array to write into.

        Returns:
            ``∂f/∂θ``, shape (n_params,).
        """
        theta = self._coordinates("coordinates", coordinates)
        g = self._coordinates("gradient", gradient)
        out = self._out(out, (self.n_params,))
        self.write_pullback(theta, g, out)
        return out

    def parameters_and_pullback(
        self,
        coordinates: ArrayLike,
        gradient: ArrayLike,
        parameters_out: FloatArray | None = None,
        pullback_out: FloatArray | None = None,
    ) -> tuple[FloatArray, FloatArray]:
        """``π(θ)`` and ``(∂π/∂θ)ᵀ g`` in one pass (:meth:`to_parameters` + :meth:`pullback`).

        Args:
            coordinates: ``θ``, shape (n_params,).
            gradient: ``g = ∂f/∂π``, shape (n_params,).
            parameters_out: Optional C-contiguous float64 (n_params,) array for ``π``.
            pullback_out: Optional C-contiguous float64 (n_params,) array for ``∂f/∂θ``.

        Returns:
            ``(π, ∂f/∂θ)``, both of shape (n_params,).

        Raises:
            NonFiniteValue: ``θ`` or ``g`` is not finite, or ``π`` overflows.
        """
        theta = self._coordinates("coordinates", coordinates)
        g = self._coordinates("gradient", gradient)
        parameters_out = self._out(parameters_out, (self.n_params,))
        pullback_out = self._out(pullback_out, (self.n_params,))
        self.write_step(theta, g, parameters_out, pullback_out)
        if not np.all(np.isfinite(parameters_out)):
            raise NonFiniteValue(
                "coordinates", "coordinates whose parameters e^{2α}, e^{θ} are finite", theta
            )
        return parameters_out, pullback_out

    def write_pullback(self, theta: FloatArray, gradient: FloatArray, out: FloatArray) -> None:
        """:meth:`pullback` without input checks.

        All three arguments must be C-contiguous float64 arrays of shape (n_params,);
        ``out`` must not alias ``theta`` or ``gradient``.
        """
        self.write_step(theta, gradient, self._parameters, out)

    def write_step(
        self,
        theta: FloatArray,
        gradient: FloatArray,
        parameters_out: FloatArray,
        pullback_out: FloatArray,
    ) -> None:
        """``π(θ)`` and ``(∂π/∂θ)ᵀ g`` together, without input checks (the control step's path).

        Per body, one broadcast product forms ``[u ⊗ u, g_b ⊗ u]`` and one matrix product
        ``_B`` turns it into ``π_b``, ``(∂π_b/∂u)ᵀ g_b`` and ``∂π_b/∂α = 2 π_b``; the chain
        rule through ``u(θ_b)`` is then one product with ``E[7:] = ∂u/∂θ_b[1:]`` and one
        row sum ``∂/∂α = g_b · 2π_b``.

        All arguments must be C-contiguous float64 arrays of shape (n_params,); the outputs
        must not alias the inputs or each other.
        """
        n = self._n_inertial
        self._load(theta)
        self._stack_gradient[...] = gradient[:n].reshape(-1, 10)
        np.multiply(self._stack_left, self._u_right, out=self._outer)
        np.matmul(self._outer_flat, _B, out=self._combined)
        parameters_out[:n].reshape(-1, 10)[...] = self._combined_pi
        result = pullback_out[:n].reshape(-1, 10)
        np.multiply(self._combined_du, self._du, out=result[:, 1:])
        np.multiply(self._stack_gradient, self._combined_2pi, out=self._product)
        np.add.reduce(self._product, axis=1, out=result[:, 0])
        self._write_nonnegative(theta, parameters_out)
        for run in self._log_runs:
            np.multiply(gradient[run], parameters_out[run], out=pullback_out[run])
        for run in self._identity_runs:  # ∂π/∂θ = 1 ("clip" and unconstrained entries)
            pullback_out[run] = gradient[run]

    # ------------------------------------------------------------------ projection
    def project(self, coordinates: FloatArray) -> FloatArray:
        """Keep ``θ`` in the domain of the map, in place, and return it.

        With ``nonnegative="clip"`` the friction / armature coordinates are clipped at 0
        (the parameter projection of adaptive control, which keeps the update a descent
        direction of the Lyapunov function on a convex set); with ``"log"`` nothing to do.

        Args:
            coordinates: ``θ``, a float64 array of shape (n_params,), modified in place.
        """
        if (
            not isinstance(coordinates, np.ndarray)
            or coordinates.shape != (self.n_params,)
            or coordinates.dtype != np.float64
        ):
            raise InvalidArgument(
                "coordinates",
                f"a float64 array of shape ({self.n_params},)",
                _describe(coordinates),
            )
        for run in self._clip_runs:
            np.maximum(coordinates[run], 0.0, out=coordinates[run])
        return coordinates
