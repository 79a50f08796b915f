"""The generalized momentum ``p = B(q) q̇`` and the model's part ``φ`` of its rate.

With the plant (1) and ``Ḃ = C + Cᵀ``, ``ṗ = u + φ(q, q̇) + τ_ext`` where::

    φ = Cᵀ(q, q̇) q̇ − g(q) − F q̇ − F_c tanh(q̇ / v_c)

is all the model says of ``ṗ`` besides the torque ``u`` and the environment's ``τ_ext``
(:mod:`.observer` integrates it). ``B`` includes ``model.armature``; ``F = diag(damping)``
and ``F_c = diag(friction)`` are the plant's friction.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .._validation import FloatArray


class MomentumDynamics:
    """``p = B(q) q̇`` [N m s] and ``φ`` [N m] of a model, into preallocated buffers.

    Args:
        model: The nominal model (inertias, armature, friction, gravity).
        coulomb_velocity: ``v_c`` [rad/s] of the smooth Coulomb sign, one or one per DOF.
    """

    def __init__(self, model: pin.Model, coulomb_velocity: float | FloatArray) -> None:
        self.model, self.data = model, model.createData()
        self._inverse_coulomb_velocity = 1.0 / coulomb_velocity
        self._damping = np.array(model.damping, dtype=np.float64)
        self._friction = np.array(model.friction, dtype=np.float64)
        self._has_coulomb = bool(np.any(self._friction != 0.0))
        self._lower = np.tril_indices(model.nv, -1)
        self._tmp = np.zeros(model.nv)

    def write(self, q: FloatArray, dq: FloatArray, p_out: FloatArray, phi_out: FloatArray) -> None:
        """``p_out ← B(q) q̇``, ``phi_out ← φ(q, q̇)`` (q (nq,), q̇ (nv,), checked by the caller)."""
        model, data = self.model, self.data
        B = pin.crba(model, data, q)
        # Pinocchio's CRBA computes the upper triangle (pinocchio 4's binding returns the
        # full matrix): copy it down so that any version gives the symmetric B.
        lower = self._lower
        B[lower] = B.T[lower]
        np.dot(B, dq, out=p_out)
        C = pin.computeCoriolisMatrix(model, data, q, dq)
        np.dot(dq, C, out=phi_out)  # Cᵀ q̇
        phi_out -= pin.computeGeneralizedGravity(model, data, q)
        tmp = self._tmp
        np.multiply(self._damping, dq, out=tmp)
        phi_out -= tmp
        if self._has_coulomb:
            np.multiply(dq, self._inverse_coulomb_velocity, out=tmp)
            np.tanh(tmp, out=tmp)
            tmp *= self._friction
            phi_out -= tmp
