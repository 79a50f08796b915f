"""The built-in plant's Runge–Kutta 4 steps, apart from what they integrate.

Both take the plant's ``acceleration(q, q̇, u)`` (eq. 1 solved for ``q̈``) and hold the
torque ``u`` over the step (zero-order hold). :class:`StackedRK4` is the vector-space one
(``nq = nv``) on preallocated stage rows; :func:`rk4_on_manifold` moves configurations
with Pinocchio's ``integrate`` (continuous joints, ``nq != nv``).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin

from .._validation import FloatArray

#: ``acceleration(q, q̇, u)``: ``q̈`` (nv,) [rad/s²] at the state for the torque ``u``.
Acceleration = Callable[[FloatArray, FloatArray, FloatArray], FloatArray]


class StackedRK4:
    """Classical RK4 on the stacked state ``s = [q; q̇]`` of a vector configuration space.

    Stage ``i`` is ``s_i = s + c_i h k_{i−1}`` (``c = 0, ½, ½, 1``) with the slope
    ``k_i = [v_i; a_i]``, ``a_i = q̈(s_i)``; then ``s ← s + h/6 (k_1 + 2k_2 + 2k_3 + k_4)``.
    Row ``i`` of one buffer holds stage ``i`` as ``[q_i, v_i, a_i]``, so that ``s_i`` and
    ``k_i`` are views (made once: a slice costs ~0.2 µs). The state returned is new arrays.

    Args:
        nv: Number of joints (``nq = nv``).
    """

    def __init__(self, nv: int) -> None:
        self.nv = nv
        stages = np.zeros((4, 3 * nv))
        self._states = [row[: 2 * nv] for row in stages]
        self._slopes = [row[nv:] for row in stages]
        self._parts = [(row[:nv], row[nv : 2 * nv], row[2 * nv :]) for row in stages]
        self._slope_rows = stages[:, nv:]
        self._weights = np.array([1.0, 2.0, 2.0, 1.0])

    def integrate(
        self,
        q: FloatArray,
        dq: FloatArray,
        tau: FloatArray,
        h: float,
        substeps: int,
        acceleration: Acceleration,
    ) -> tuple[FloatArray, FloatArray]:
        """``substeps`` steps of ``h`` [s] from ``(q, q̇)`` with ``tau`` [N m] held."""
        states, slopes, parts = self._states, self._slopes, self._parts
        state = np.concatenate((q, dq))
        for _ in range(substeps):
            states[0][...] = state
            for i, c in enumerate((0.0, 0.5 * h, 0.5 * h, h)):
                if i:
                    np.multiply(slopes[i - 1], c, out=states[i])
                    states[i] += state
                q_i, v_i, a_i = parts[i]
                a_i[...] = acceleration(q_i, v_i, tau)
            state = state + (h / 6.0) * (self._weights @ self._slope_rows)
        return state[: self.nv], state[self.nv :]


def rk4_on_manifold(
    model: pin.Model,
    q: FloatArray,
    dq: FloatArray,
    tau: FloatArray,
    h: float,
    substeps: int,
    acceleration: Acceleration,
) -> tuple[FloatArray, FloatArray]:
    """Classical RK4 whose configuration stages are ``q ⊕ c h v`` (``pin.integrate``)."""

    def advance(q: FloatArray, v: FloatArray, dt: float) -> FloatArray:
        return pin.integrate(model, q, v * dt)

    for _ in range(substeps):
        a1 = acceleration(q, dq, tau)
        v2 = dq + 0.5 * h * a1
        q2 = advance(q, dq, 0.5 * h)
        a2 = acceleration(q2, v2, tau)
        v3 = dq + 0.5 * h * a2
        q3 = advance(q, v2, 0.5 * h)
        a3 = acceleration(q3, v3, tau)
        v4 = dq + h * a3
        q4 = advance(q, v3, h)
        a4 = acceleration(q4, v4, tau)
        q = advance(q, (dq + 2.0 * v2 + 2.0 * v3 + v4) / 6.0, h)
        dq = dq + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
    return q, dq
