"""The correspondence of Pinocchio's joints and MuJoCo's, by name.

Pinocchio's ``q`` (nq,) and ``v`` (nv,) and MuJoCo's ``qpos`` and ``qvel`` order the same
joints differently, and a continuous revolute joint is ``(cos θ, sin θ)`` in Pinocchio and
the angle ``θ`` in MuJoCo. States cross between the two only through :class:`JointMap`.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pinocchio as pin

from ..._validation import FloatArray
from ...errors import PlantMismatch

_ONE_DOF = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))


class JointMap:
    """Pinocchio's ``q``/``v`` indices mapped to MuJoCo's ``qpos``/``qvel``, by joint name.

    Args:
        model: The Pinocchio model.
        m: MuJoCo's model of the same arm.

    Attributes:
        dof: MuJoCo's ``qvel`` index of each Pinocchio velocity index (nv,).

    Raises:
        PlantMismatch: A joint is not a one-DoF hinge or slide in both.
    """

    def __init__(self, model: pin.Model, m: mujoco.MjModel) -> None:
        self.nq, self.nv = model.nq, model.nv
        self.dof = np.zeros(model.nv, dtype=int)
        qidx, qadr = [], []
        self.continuous: list[tuple[int, int]] = []  # (Pinocchio's cos index, MuJoCo's qpos)
        for j in range(1, model.njoints):
            joint, mj = model.joints[j], m.joint(model.names[j])
            if joint.nv != 1 or int(mj.type[0]) not in _ONE_DOF:
                raise PlantMismatch(f"joint {model.names[j]}: only 1-DoF joints are supported")
            self.dof[joint.idx_v] = int(mj.dofadr[0])
            if joint.nq == 1:
                qidx.append(joint.idx_q)
                qadr.append(int(mj.qposadr[0]))
            else:  # continuous revolute: (cos, sin)
                self.continuous.append((joint.idx_q, int(mj.qposadr[0])))
        self._qidx, self._qadr = np.array(qidx, dtype=int), np.array(qadr, dtype=int)

    def write(self, data: mujoco.MjData, q: FloatArray, dq: FloatArray) -> None:
        """Set MuJoCo's ``qpos`` and ``qvel`` to Pinocchio's ``(q, q̇)``."""
        data.qpos[self._qadr] = q[self._qidx]
        for idx, adr in self.continuous:
            data.qpos[adr] = math.atan2(q[idx + 1], q[idx])
        data.qvel[self.dof] = dq

    def configuration(self, data: mujoco.MjData) -> FloatArray:
        """Pinocchio's ``q`` (nq,) of MuJoCo's ``qpos`` (a new array)."""
        q = np.empty(self.nq)
        q[self._qidx] = data.qpos[self._qadr]
        for idx, adr in self.continuous:
            angle = float(data.qpos[adr])
            q[idx], q[idx + 1] = math.cos(angle), math.sin(angle)
        return q

    def velocity(self, data: mujoco.MjData) -> FloatArray:
        """Pinocchio's ``v`` (nv,) of MuJoCo's ``qvel`` (a new array)."""
        return np.array(data.qvel[self.dof])

    def neutral(self) -> FloatArray:
        """Pinocchio's neutral ``q``: zero angles and offsets (``(1, 0)`` on a continuous joint)."""
        q = np.zeros(self.nq)
        for idx, _ in self.continuous:
            q[idx] = 1.0
        return q
