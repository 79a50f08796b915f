"""What the built-in plant hands to ``aba``: the torque less friction and contact (eq. 1).

Pinocchio's articulated-body algorithm solves ``B q̈ + C q̇ + g = τ`` (``B`` with the rotor
inertia ``model.armature``). The plant's other terms go into ``τ``:

    τ = u − F q̇ − F_c tanh(q̇ / v_c) − Jᵀ h        (eqs. 1, 5–6)

with the viscous and Coulomb friction of the model (``model.damping``, ``model.friction``:
no Pinocchio algorithm applies them) and the wrench ``h`` of the surface at the tip.
:class:`AppliedTorque` computes it with NumPy for any arm (:meth:`~AppliedTorque.array`),
and in Python floats for two joints (:meth:`~AppliedTorque.pair`), where a NumPy call
(~0.4 µs whatever the size) costs ten float operations.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from .._validation import FloatArray
from ..errors import NonFiniteValue
from .surfaces import ContactPlane, Surface

_WORLD_ALIGNED = pin.LOCAL_WORLD_ALIGNED


class AppliedTorque:
    """``u − F q̇ − F_c tanh(q̇ / v_c) − Jᵀ h`` at a state [N m].

    Args:
        model: The plant's model (its ``damping`` and ``friction`` are read as views).
        data: The plant's data: a contact's Jacobian call also places the tip in
            ``data.oMf`` (the plant's tip view follows it).
        frame: The tip frame's id.
        coulomb_velocity: ``v_c`` [rad/s] of the smooth Coulomb sign.
        contact: The surface, or ``None`` (settable: a fault moves it mid-run).
    """

    def __init__(
        self,
        model: pin.Model,
        data: pin.Data,
        frame: int,
        coulomb_velocity: float,
        contact: Surface | None,
    ) -> None:
        self.model, self.data, self.frame = model, data, frame
        self.coulomb_velocity = coulomb_velocity
        # Views of the model's friction (reading the attribute costs ~0.3 µs a time).
        self.damping, self.friction = model.damping, model.friction
        self.has_coulomb = bool(np.any(self.friction != 0))
        nv = model.nv
        self._total, self._coulomb, self._contact_torque = np.zeros((3, nv))
        self.wrench = np.zeros(6)  # its moment part is never written: zero
        self._wrench_force = self.wrench[:3]
        #: The tip's world position: a view of ``data.oMf`` that follows every update.
        self.tip = data.oMf[frame].translation
        self.contact = contact

    @property
    def contact(self) -> Surface | None:
        """The environment, or ``None`` for free space."""
        return self._contact

    @contact.setter
    def contact(self, surface: Surface | None) -> None:
        self._contact = surface
        # A frictionless plane's depth terms ``(n, x0)``, for the inline depth.
        if isinstance(surface, ContactPlane) and surface.friction == 0.0:
            self._plane: tuple[float, ...] | None = surface.depth_terms
        else:
            self._plane = None

    @property
    def simple_contact(self) -> bool:
        """Whether the contact is a frictionless plane (the paper's) or none: the cases
        :meth:`pair` computes."""
        return self._contact is None or self._plane is not None

    def plane_depth(self) -> float:
        """The placed tip's depth in the frictionless plane, ``n·(x − x0)`` [m], in Python
        floats as :meth:`ContactPlane.penetration` (indexing NumPy costs ~0.1 µs an entry)."""
        assert self._plane is not None
        n0, n1, n2, p0, p1, p2 = self._plane
        x0, x1, x2 = self.tip.tolist()
        return n0 * (x0 - p0) + n1 * (x1 - p1) + n2 * (x2 - p2)

    def plane_wrench(self, out: FloatArray) -> FloatArray:
        """The frictionless plane's wrench at the placed tip (6,), written into ``out``:
        :meth:`ContactPlane.wrench` with the depth inline.

        Raises:
            NonFiniteValue: The tip is not finite (as :meth:`ContactPlane.wrench`).
        """
        assert self._contact is not None
        depth = self.plane_depth()
        if not math.isfinite(depth):
            raise NonFiniteValue("x", "a finite position", f"{self.tip}")
        if depth > 0.0:
            stiffness = self._contact.stiffness
            np.multiply(self._contact.normal, stiffness * depth, out=self._wrench_force)
        else:
            self._wrench_force.fill(0.0)
        out[:] = self.wrench
        return out

    def array(self, q: FloatArray, dq: FloatArray, tau: FloatArray) -> FloatArray:
        """The torque (nv,) [N m] at ``(q, q̇)`` for the command ``tau``, in a buffer that
        the next call overwrites (any arm; NumPy)."""
        total = self._total
        np.multiply(self.damping, dq, out=total)
        np.subtract(tau, total, out=total)
        if self.has_coulomb:
            coulomb = self._coulomb
            np.divide(dq, self.coulomb_velocity, out=coulomb)
            np.tanh(coulomb, out=coulomb)
            coulomb *= self.friction
            total -= coulomb
        contact = self._contact
        if contact is None:
            return total
        # One call: the Jacobian also runs the forward kinematics and places the tip.
        J = pin.computeFrameJacobian(self.model, self.data, q, self.frame, _WORLD_ALIGNED)
        if self._plane is not None:
            depth = self.plane_depth()
            if depth <= 0.0:
                return total
            np.multiply(contact.normal, contact.stiffness * depth, out=self._wrench_force)
        elif contact.penetration(self.tip) <= 0.0:
            return total
        elif contact.friction > 0.0:
            contact.wrench(self.tip, self.wrench, J[:3] @ dq)
        else:  # a curved surface: its local normal at the tip
            contact.wrench(self.tip, self.wrench)
        self.wrench.dot(J, out=self._contact_torque)
        total -= self._contact_torque
        return total

    def pair(
        self, q: FloatArray, v: FloatArray, floats: tuple[float, float, float, float]
    ) -> tuple[float, float]:
        """The same torque for two joints, in Python floats [N m]: the operations of
        :meth:`array` in its order, so the same numbers, for a frictionless plane or no
        contact (:attr:`simple_contact`).

        Args:
            q: The configuration (2,) [rad], for the Jacobian call.
            v: The velocity (2,) [rad/s], for the Coulomb term: NumPy's ``tanh``, as in
                :meth:`array` (``math.tanh`` can differ from it by an ulp).
            floats: ``(q̇_1, q̇_2, u_1, u_2)``: the velocity [rad/s] and the command [N m].
        """
        v0, v1, u0, u1 = floats
        d0, d1 = self.damping.tolist()
        f0, f1 = u0 - d0 * v0, u1 - d1 * v1
        if self.has_coulomb:
            (c0, c1), (s0, s1) = self.friction.tolist(), np.tanh(v / self.coulomb_velocity).tolist()
            f0, f1 = f0 - s0 * c0, f1 - s1 * c1
        plane = self._plane
        if plane is None:  # no contact (simple_contact: not another surface)
            return f0, f1
        J = pin.computeFrameJacobian(self.model, self.data, q, self.frame, _WORLD_ALIGNED)
        depth = self.plane_depth()
        if depth <= 0.0:
            return f0, f1
        force = self._contact.stiffness * depth  # type: ignore[union-attr]
        w0, w1, w2 = plane[0] * force, plane[1] * force, plane[2] * force
        (j00, j01), (j10, j11), (j20, j21) = J[:3].tolist()
        return f0 - (w0 * j00 + w1 * j10 + w2 * j20), f1 - (w0 * j01 + w1 * j11 + w2 * j21)
