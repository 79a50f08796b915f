"""The log-Cholesky map ``θ ↦ π(θ)`` onto the physically consistent parameters.

A body's parameters ``π_b`` are physical when its pseudo-inertia ``J(π_b)`` is positive
definite (:mod:`~adaptive_interaction.dynamics.physical`, Wensing et al. 2018).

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

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._not_copyable import ViewsNotCopied
from .._validation import FloatArray, _describe, output_buffer, vector
from ..errors import InvalidArgument, NonFiniteValue
from .log_cholesky_bodies import BodyBatch, cholesky_coordinates
from .nonnegative_entries import NonnegativeEntries, NonnegativeMap
from .physical import (
    NonPhysicalParameters,
    _body_names,
    _checked_regressor,
    massless_bodies,
    nonnegative_indices,
    physical_violations,
    with_unit_bodies,
)
from .regressor import Regressor

__all__ = ["LogCholeskyMap", "NonnegativeMap"]


def _check_in_domain(chart: LogCholeskyMap, pi: FloatArray) -> None:
    """Raise :class:`NonPhysicalParameters` unless ``π`` has log-Cholesky coordinates:
    every body physical (the massless ones exactly zero), no negative friction or armature,
    none zero with ``nonnegative="log"``."""
    names = chart.regressor.parameter_names
    violations = [
        f"{names[10 * b]}: the robot's model has no mass on {names[10 * b].split('.')[0]}, "
        f"which the map holds at zero; got {pi[10 * b : 10 * b + 10]}"
        for b in chart.massless
        if np.any(pi[10 * b : 10 * b + 10])
    ]
    violations += physical_violations(chart.regressor, with_unit_bodies(pi, chart.massless))
    if chart.nonnegative == "log":
        violations.extend(
            f"{names[i]} = 0 has no coordinate θ = log(π) (use nonnegative='clip')"
            for i in chart.nonnegative_indices
            if pi[i] == 0.0
        )
    if violations:
        raise NonPhysicalParameters("parameters", violations)


def _hold(held: np.ndarray | None, *arrays: FloatArray) -> None:
    """Zero the massless bodies' entries ``held`` of ``arrays`` (nothing if ``None``)."""
    if held is not None:
        for array in arrays:
            array[held] = 0.0


def _check_finite(parameters: FloatArray, theta: FloatArray) -> None:
    """Raise :class:`NonFiniteValue` (about ``theta``) unless ``parameters`` is finite."""
    if not np.all(np.isfinite(parameters)):
        raise NonFiniteValue(
            "coordinates", "coordinates whose parameters e^{2α}, e^{θ} are finite", theta
        )


def _check_float64(name: str, value: object, shape: tuple[int, ...]) -> None:
    """Raise :class:`InvalidArgument` unless ``value`` is a float64 array of ``shape``."""
    if not isinstance(value, np.ndarray) or value.shape != shape or value.dtype != np.float64:
        raise InvalidArgument(name, f"a float64 array of shape {shape}", _describe(value))


class LogCholeskyMap(ViewsNotCopied):
    """Smooth map ``θ ↦ π(θ)`` onto the physical parameters (Rucker & Wensing 2022).

    ``θ`` has the layout of ``π`` (``n_params`` entries): per moving body the ten
    log-Cholesky coordinates ``[α, d₁, d₂, d₃, s₁₂, s₂₃, s₁₃, t₁, t₂, t₃]`` (Pinocchio's
    order; ``m = e^{2α}`` [kg], centre of mass ``t`` [m], ``e^{d_i}``, ``s_ij`` the Cholesky
    factor of the second moment about the centre of mass divided by ``m`` [m]), then one
    coordinate per non-inertial entry: ``π_i = e^{θ_i}`` for friction and armature with
    ``nonnegative="log"``, ``π_i = max(θ_i, 0)`` with ``"clip"``, ``π_i = θ_i`` for any
    other entry. ``∂π/∂θ`` is block diagonal (10 × 10 per body, diagonal elsewhere). A body
    the model leaves massless (:func:`~.physical.massless_bodies`) has no coordinates: the
    map holds its ``π_b`` at zero for every ``θ`` (``θ_b`` ignored, a zero Jacobian block).

    The per-step methods (:meth:`to_parameters`, :meth:`pullback` and their unchecked
    ``write_*`` variants) evaluate all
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
        massless: The massless bodies, held at zero.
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
        self._entries = NonnegativeEntries(
            self.n_params, self._n_inertial, self.nonnegative_indices, nonnegative
        )
        self._bodies = BodyBatch(self.n_bodies)
        self._parameters = np.empty(self.n_params)
        self.massless = massless_bodies(regressor)
        held = [10 * b + k for b in self.massless for k in range(10)]
        self._held = np.array(held, dtype=np.intp) if held else None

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
        _check_in_domain(self, pi)
        n = self._n_inertial
        bodies = with_unit_bodies(pi[:n], self.massless).reshape(-1, 10)
        cholesky_coordinates(bodies, out[:n].reshape(-1, 10))
        _hold(self._held, out)  # (any finite value: the map ignores them)
        self._entries.coordinates(pi, out)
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
        _check_finite(out, theta)
        return out

    def write_parameters(self, theta: FloatArray, out: FloatArray) -> None:
        """:meth:`to_parameters` without input checks.

        ``theta`` and ``out`` must be C-contiguous float64 arrays of shape (n_params,).
        """
        self._bodies.parameters(theta, out)
        _hold(self._held, out)
        self._entries.parameters(theta, out)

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
        blocks[list(self.massless)] = 0.0
        return blocks, self._entries.jacobian_diagonal(theta)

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

    def write_pullback(
        self,
        theta: FloatArray,
        gradient: FloatArray,
        out: FloatArray,
        parameters: FloatArray | None = None,
        loaded: bool = False,
    ) -> None:
        """:meth:`pullback` without input checks; all arguments C-contiguous float64 arrays
        of shape (n_params,), ``out`` aliasing none. Given ``parameters = π(θ)`` (as
        :meth:`write_parameters` wrote it: the control step keeps it) it skips ``u ⊗ u``;
        ``loaded``: this map's last evaluation was that one (its exponentials are reused)."""
        if parameters is None:
            self.write_step(theta, gradient, self._parameters, out)
            return
        self._bodies.pullback(theta, parameters, gradient, out, loaded)
        _hold(self._held, out)
        self._entries.pullback(gradient, parameters, out)

    def write_step(
        self,
        theta: FloatArray,
        gradient: FloatArray,
        parameters_out: FloatArray,
        pullback_out: FloatArray,
    ) -> None:
        """``π(θ)`` and ``(∂π/∂θ)ᵀ g`` together, without input checks (the control step's path).

        Per body, one broadcast product forms ``[u ⊗ u, g_b ⊗ u]`` and one matrix product
        with ``B`` (:data:`~.log_cholesky_bodies.STEP_MATRIX`) turns it into ``π_b``,
        ``(∂π_b/∂u)ᵀ g_b`` and ``∂π_b/∂α = 2 π_b``; the chain rule through ``u(θ_b)`` is
        then one product with ``E[7:] = ∂u/∂θ_b[1:]`` and one row sum ``∂/∂α = g_b · 2π_b``.

        All arguments must be C-contiguous float64 arrays of shape (n_params,); the outputs
        must not alias the inputs or each other.
        """
        self._bodies.step(theta, gradient, parameters_out, pullback_out)
        _hold(self._held, parameters_out, pullback_out)
        self._entries.parameters(theta, parameters_out)
        self._entries.pullback(gradient, parameters_out, pullback_out)

    # ------------------------------------------------------------------ projection
    def project(self, coordinates: FloatArray) -> FloatArray:
        """Keep ``θ`` in the domain of the map, in place, and return it.

        With ``nonnegative="clip"`` the friction / armature coordinates are clipped at 0
        (the parameter projection of adaptive control, which keeps the update a descent
        direction of the Lyapunov function on a convex set); with ``"log"`` nothing to do.

        Args:
            coordinates: ``θ``, a float64 array of shape (n_params,), modified in place.
        """
        _check_float64("coordinates", coordinates, (self.n_params,))
        self._entries.project(coordinates)
        return coordinates
