"""The log-Cholesky map's part on the entries of ``π`` that are not a body's inertia.

Friction and armature (names ending in ``.fv``, ``.Ia``, ``.fc``) must be ``>= 0``: they
map by ``π_i = e^{θ_i}`` (``"log"``: smooth, always > 0) or ``π_i = max(θ_i, 0)``
(``"clip"``: holds a 0 the URDF gives); any other non-inertial entry is ``π_i = θ_i``.
The entries are handled as runs of consecutive indices of one kind (usually one run), so
each map is a few slice operations.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from .._validation import FloatArray

#: How a friction or rotor-inertia entry maps to its coordinate: ``"log"`` (positive),
#: or ``"clip"`` (``max(θ, 0)``, which holds a 0 the URDF gives).
NonnegativeMap = Literal["log", "clip"]


def _runs(constrained: np.ndarray, start: int) -> list[tuple[slice, bool]]:
    """Runs of consecutive entries of ``constrained[start:]`` with the same value, as
    ``(slice, value)`` in order (none when ``start == constrained.size``)."""
    runs: list[tuple[slice, bool]] = []
    stop = constrained.size
    for i in range(start + 1, stop + 1):
        if i == stop or constrained[i] != constrained[start]:
            runs.append((slice(start, i), bool(constrained[start])))
            start = i
    return runs


class NonnegativeEntries:
    """``θ ↔ π`` on the entries after the bodies' (from ``n_inertial`` on).

    Args:
        n_params: Length of ``π`` and ``θ``.
        n_inertial: Number of inertial entries (ten per body), which come first.
        indices: The friction and armature entries (``>= 0``).
        nonnegative: ``"log"`` or ``"clip"``.
    """

    def __init__(
        self, n_params: int, n_inertial: int, indices: np.ndarray, nonnegative: NonnegativeMap
    ) -> None:
        self.n_params, self.n_inertial = n_params, n_inertial
        constrained = np.zeros(n_params, dtype=bool)
        constrained[indices] = True
        runs = _runs(constrained, n_inertial)
        self.log_runs = [run for run, c in runs if c and nonnegative == "log"]
        self.clip_runs = [run for run, c in runs if c and nonnegative == "clip"]
        self.identity_runs = [run for run, c in runs if not (c and nonnegative == "log")]
        self.free_runs = [run for run, c in runs if not c]

    def coordinates(self, pi: FloatArray, out: FloatArray) -> None:
        """``θ_i`` of the entries ``π_i`` (``log`` on the ``"log"`` runs, else ``π_i``)."""
        for run in self.log_runs:
            np.log(pi[run], out=out[run])
        for run in self.identity_runs:
            out[run] = pi[run]

    def parameters(self, theta: FloatArray, out: FloatArray) -> None:
        """``π_i(θ_i)`` of the entries, into ``out``."""
        for run in self.log_runs:
            np.exp(theta[run], out=out[run])
        for run in self.clip_runs:
            np.maximum(theta[run], 0.0, out=out[run])
        for run in self.free_runs:
            out[run] = theta[run]

    def pullback(self, gradient: FloatArray, parameters: FloatArray, out: FloatArray) -> None:
        """``(∂π/∂θ)ᵀ g`` on the entries: ``g π`` on the ``"log"`` runs (``∂π/∂θ = π``),
        ``g`` on the others (``"clip"``, on its feasible set, and unconstrained)."""
        for run in self.log_runs:
            np.multiply(gradient[run], parameters[run], out=out[run])
        for run in self.identity_runs:
            out[run] = gradient[run]

    def jacobian_diagonal(self, theta: FloatArray) -> FloatArray:
        """``∂π_i/∂θ_i`` of the entries (n_params − n_inertial,)."""
        n = self.n_inertial
        diagonal = np.ones(self.n_params - n)
        for run in self.log_runs:
            diagonal[run.start - n : run.stop - n] = np.exp(theta[run])
        return diagonal

    def project(self, theta: FloatArray) -> None:
        """Clip the ``"clip"`` entries of ``θ`` at 0, in place."""
        for run in self.clip_runs:
            np.maximum(theta[run], 0.0, out=theta[run])
