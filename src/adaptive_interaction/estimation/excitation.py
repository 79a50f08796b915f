"""Online excitation monitor: is the motion rich enough for the estimates to converge?

The estimates of law (8) converge only under persistent excitation (eq. 12): there are
``T, α > 0`` with ``∫_t^{t+T} Y_aᵀ Y_a ds ≥ α I`` for all ``t``. In contact (law 15) the
condition on the wrench alone is (18): ``∫ S J Jᵀ Sᵀ ds ≥ α I``. The monitor keeps both
integrals over a sliding exponential window of length ``window``,

    M(t + dt) = e^{−dt/window} M(t) + dt · Y_aᵀ Y_a,

and reports, every ``every`` steps, for each:

* the rank (eigenvalues above ``1e-9`` of the largest),
* the smallest eigenvalue above that, and
* the condition number (largest / that smallest),

all of the matrix normalised by its diagonal (``M_ij / √(M_ii M_jj)``), so that the
numbers do not depend on the units of the parameters. A full-parameter regressor always has
a rank below ``p`` (most inertial parameters are not identifiable, see
:mod:`~adaptive_interaction.dynamics.base_parameters`): the rank then says how many combinations are
excited, and ``Regressor(robot, base=True)`` makes full rank reachable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import FloatArray, positive_scalar
from ..errors import InvalidArgument, NonFiniteValue

#: Eigenvalues below this fraction of the largest count as zero.
RANK_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Excitation:
    """One report of a windowed information matrix (normalised by its diagonal)."""

    rank: int
    smallest: float
    condition: float

    @classmethod
    def of(cls, information: FloatArray) -> Excitation:
        """The report of an information matrix (symmetric positive semi-definite)."""
        information = np.asarray(information, dtype=float)
        if information.ndim != 2 or information.shape[0] != information.shape[1]:
            raise InvalidArgument("information", "a square matrix", f"shape {information.shape}")
        if not np.all(np.isfinite(information)):
            raise NonFiniteValue("information", "finite values", "NaN or inf")
        diagonal = np.diag(information)
        excited = diagonal > RANK_TOLERANCE * max(float(np.max(diagonal, initial=0.0)), 1e-300)
        if not np.any(excited):
            return cls(0, 0.0, math.inf)
        scale = np.sqrt(diagonal[excited])
        normalised = information[np.ix_(excited, excited)] / np.outer(scale, scale)
        eigenvalues = np.linalg.eigvalsh(0.5 * (normalised + normalised.T))
        nonzero = eigenvalues[eigenvalues > RANK_TOLERANCE * eigenvalues[-1]]
        return cls(int(nonzero.size), float(nonzero[0]), float(nonzero[-1] / nonzero[0]))


class ExcitationMonitor:
    """Windowed ``∫ Y_aᵀ Y_a dt`` (12) and ``∫ S J Jᵀ Sᵀ dt`` (18), updated every step.

    Args:
        n_params: Number of columns of ``Y_a`` (``p + r``).
        n_wrench: Number of estimated wrench components ``r``.
        window: Window length [s], > 0.
        every: Steps between two eigenvalue reports, >= 1 (the accumulation itself runs
            every step).

    Attributes:
        regressor: The last :class:`Excitation` of (12) (``None`` before the first).
        wrench: The last :class:`Excitation` of (18).
    """

    def __init__(self, n_params: int, n_wrench: int, window: float, every: int = 20) -> None:
        for name, value in (("n_params", n_params), ("n_wrench", n_wrench), ("every", every)):
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise InvalidArgument(name, "an integer >= 1", repr(value))
        self.every = every
        self.window = window
        self._information = np.zeros((n_params, n_params))
        self._wrench_information = np.zeros((n_wrench, n_wrench))
        self._work = np.zeros((n_params, n_params))
        self._wrench_work = np.zeros((n_wrench, n_wrench))
        self._steps = 0
        self.regressor: Excitation | None = None
        self.wrench: Excitation | None = None

    @property
    def window(self) -> float:
        """The window's length [s], > 0 (checked when set; the decay follows it)."""
        return self._window

    @window.setter
    def window(self, value: float) -> None:
        self._window = positive_scalar("window", value)
        self._decay, self._decay_dt = 1.0, 0.0  # (recomputed at the next step's dt)

    def reset(self) -> None:
        """Empty the window."""
        self._information[:] = 0.0
        self._wrench_information[:] = 0.0
        self._steps = 0
        self.regressor = self.wrench = None

    def update(
        self, regressor_transposed: FloatArray | None, wrench_jacobian: FloatArray, dt: float
    ) -> None:
        """Add one step.

        Args:
            regressor_transposed: ``Y_aᵀ``, shape (p + r, nv), or ``None`` when this step
                did not evaluate the regressor (contact phase): (12) then only decays.
            wrench_jacobian: ``S J``, shape (r, nv).
            dt: Step [s], > 0.
        """
        if not (isinstance(dt, float) and 0.0 < dt < math.inf):
            dt = positive_scalar("dt", dt)
        for name, value, rows in (
            ("regressor_transposed", regressor_transposed, self._information.shape[0]),
            ("wrench_jacobian", wrench_jacobian, self._wrench_information.shape[0]),
        ):
            if (value is not None or name == "wrench_jacobian") and not (
                isinstance(value, np.ndarray)
                and value.ndim == 2
                and value.shape[0] == rows
                and value.dtype == np.float64
            ):
                raise InvalidArgument(
                    name, f"a 2-D array with {rows} rows", getattr(value, "shape", repr(value))
                )
        if dt != self._decay_dt:
            self._decay, self._decay_dt = math.exp(-dt / self._window), dt
        decay = self._decay
        self._information *= decay
        if regressor_transposed is not None:
            np.dot(regressor_transposed, regressor_transposed.T, out=self._work)
            self._work *= dt
            self._information += self._work
        self._wrench_information *= decay
        np.dot(wrench_jacobian, wrench_jacobian.T, out=self._wrench_work)
        self._wrench_work *= dt
        self._wrench_information += self._wrench_work
        self._steps += 1
        if self._steps % self.every == 1 or self.every == 1:
            # A NaN/inf input poisons the window: reported here (Excitation.of raises), at
            # most ``every`` steps after it came.
            self.regressor = Excitation.of(self._information)
            self.wrench = Excitation.of(self._wrench_information)

    @property
    def information(self) -> FloatArray:
        """The windowed ``∫ Y_aᵀ Y_a dt`` (p + r, p + r) (a copy)."""
        return self._information.copy()

    @property
    def wrench_information(self) -> FloatArray:
        """The windowed ``∫ S J Jᵀ Sᵀ dt`` (r, r) (a copy)."""
        return self._wrench_information.copy()
