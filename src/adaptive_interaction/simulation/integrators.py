"""The built-in plant's Runge–Kutta 4 steps, apart from what they integrate.

Both take the plant's ``acceleration(q, q̇, u)`` (eq. 1 solved for ``q̈``) and hold the
torque ``u`` over the step (zero-order hold). :class:`StackedRK4` is the vector-space one
(``nq = nv``) on preallocated stage rows, :class:`TwoJointRK4` the same in Python floats
for two joints; :func:`rk4_on_manifold` moves configurations with Pinocchio's
``integrate`` (continuous joints, ``nq != nv``). :class:`ImplicitEuler` is semi-implicit
Euler, linearly implicit in the joint friction (stable whatever the friction).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin

from .._validation import FloatArray
from .applied_torque import AppliedTorque

#: ``acceleration(q, q̇, u)``: ``q̈`` (nv,) [rad/s²] at the state for the torque ``u``.
Acceleration = Callable[[FloatArray, FloatArray, FloatArray], FloatArray]


class StackedRK4:
    """Classical RK4 on the stacked state ``s = [q; q̇]`` of a vector configuration space.

    Stage ``i`` is ``s_i = s + c_i h k_{i−1}`` (``c = 0, ½, ½, 1``) with the slope
    ``k_i = [v_i; a_i]``, ``a_i = q̈(s_i)``; then ``s ← s + h/6 (k_1 + 2k_2 + 2k_3 + k_4)``.
    Row ``i`` of one buffer holds stage ``i`` as ``[q_i, v_i, a_i]``, so that ``s_i`` and
    ``k_i`` are views (made once: a slice costs ~0.2 µs). The state returned is new: ``q``
    and ``q̇`` are views of one new array.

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


class TwoJointRK4:
    """:class:`StackedRK4` for two joints (``nq = nv = 2``, the paper's arm), in Python
    floats: the same operations in the same order, so the same numbers to one ulp (tested;
    the stacked RK4's BLAS products round by the machine's kernel, these do not), at about
    half the cost (a NumPy call costs ~0.4 µs on a 2-vector, a float operation ~30 ns).

    Args:
        model: The plant's model.
        data: The plant's data.
        torque: The plant's :class:`~.applied_torque.AppliedTorque` (its ``pair``: a
            frictionless plane or no contact).
    """

    def __init__(self, model: pin.Model, data: pin.Data, torque: AppliedTorque) -> None:
        self.model, self.data, self.torque = model, data, torque
        self._q, self._v, self._u = np.zeros(2), np.zeros(2), np.zeros(2)  # aba's arguments

    def _acceleration(
        self, q0: float, q1: float, v0: float, v1: float, tau: tuple[float, float]
    ) -> list[float]:
        """``q̈`` (eq. 1) at the state ``(q0, q1, v0, v1)`` for the command ``tau``."""
        q, v, u = self._q, self._v, self._u
        q[0], q[1], v[0], v[1] = q0, q1, v0, v1
        u[0], u[1] = self.torque.pair(q, v, (v0, v1, *tau))
        return pin.aba(self.model, self.data, q, v, u).tolist()

    def integrate(
        self, q: FloatArray, dq: FloatArray, tau: FloatArray, h: float, substeps: int
    ) -> tuple[FloatArray, FloatArray]:
        """``substeps`` steps of ``h`` [s] from ``(q, q̇)`` with ``tau`` [N m] held."""
        (q0, q1), (v0, v1) = q.tolist(), dq.tolist()
        u0, u1 = tau.tolist()
        command, acceleration = (u0, u1), self._acceleration
        half, sixth = 0.5 * h, h / 6.0
        for _ in range(substeps):
            a0, a1 = acceleration(q0, q1, v0, v1, command)
            w0, w1 = v0 + half * a0, v1 + half * a1  # stage 2's velocity
            b0, b1 = acceleration(q0 + half * v0, q1 + half * v1, w0, w1, command)
            x0, x1 = v0 + half * b0, v1 + half * b1  # stage 3's
            c0, c1 = acceleration(q0 + half * w0, q1 + half * w1, x0, x1, command)
            y0, y1 = v0 + h * c0, v1 + h * c1  # stage 4's
            d0, d1 = acceleration(q0 + h * x0, q1 + h * x1, y0, y1, command)
            q0 += sixth * (v0 + 2.0 * w0 + 2.0 * x0 + y0)
            q1 += sixth * (v1 + 2.0 * w1 + 2.0 * x1 + y1)
            v0 += sixth * (a0 + 2.0 * b0 + 2.0 * c0 + d0)
            v1 += sixth * (a1 + 2.0 * b1 + 2.0 * c1 + d1)
        return np.array([q0, q1]), np.array([v0, v1])


class ImplicitEuler:
    """Semi-implicit Euler, linearly implicit in the joint friction.

    With ``D = F + F_c s'(q̇)`` the friction's slope, ``(B + h D)(q̇⁺ − q̇) = h (u − F q̇
    − F_c s(q̇) − ...)``: ``aba`` on a model whose armature is raised by ``h D`` computes
    exactly that, so joints whose friction is large against their inertia (``D / B ≫
    1/h``: light wrists with URDF damping and Coulomb friction) stay stable. Then
    ``q⁺ = q ⊕ h q̇⁺``.

    Args:
        model: The plant's model (copied: the copy's armature is raised at each step).
        torque: The plant's :class:`~.applied_torque.AppliedTorque` (the friction's
            ``coulomb_velocity`` is read from it at each step).
    """

    def __init__(self, model: pin.Model, torque: AppliedTorque) -> None:
        self.model, self.torque = model, torque
        self._raised = model.copy()
        self._data = self._raised.createData()
        self._vector_q = model.nq == model.nv

    def integrate(
        self, q: FloatArray, dq: FloatArray, tau: FloatArray, h: float, substeps: int
    ) -> tuple[FloatArray, FloatArray]:
        """``substeps`` steps of ``h`` [s] from ``(q, q̇)`` with ``tau`` [N m] held."""
        base, raised, torque = self.model, self._raised, self.torque
        for _ in range(substeps):
            slope = base.damping
            if torque.has_coulomb:
                scale = torque.coulomb_velocity
                with np.errstate(over="ignore"):  # past |q̇| ≈ 355 v_c: cosh² is inf, slope 0
                    slope = slope + base.friction / scale / np.cosh(dq / scale) ** 2
            raised.armature = base.armature + h * slope
            dq = dq + h * pin.aba(raised, self._data, q, dq, torque.array(q, dq, tau))
            q = q + dq * h if self._vector_q else pin.integrate(base, q, dq * h)
        return q, dq
