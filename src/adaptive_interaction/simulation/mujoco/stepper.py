"""One plant step in MuJoCo: a torque held over ``dt``, the state kept if it diverges.

The rollback buffers are made once; the data's arrays, the integrator and the period are
read from the model and data at every step, so a change to ``model.opt`` (or a copy of
the plant) is followed.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from ..._validation import FloatArray
from ...errors import SimulationDiverged

_INTEGRATORS = {
    int(mujoco.mjtIntegrator.mjINT_RK4): lambda m, d: mujoco.mj_RungeKutta(m, d, 4),
    int(mujoco.mjtIntegrator.mjINT_EULER): mujoco.mj_Euler,
}


class MujocoStepper:
    """Advances ``(m, d)`` with a joint torque on the DOFs ``dof`` (nv,).

    Args:
        m, d: The compiled model and its data (left evaluated at the new state).
        dof: MuJoCo's DOF address of each of Pinocchio's velocity indices, shape (nv,).
    """

    def __init__(self, m: mujoco.MjModel, d: mujoco.MjData, dof: np.ndarray) -> None:
        self.m, self.d = m, d
        contiguous = len(dof) > 0 and np.array_equal(dof, np.arange(dof[0], dof[0] + len(dof)))
        self._dof: slice | np.ndarray = slice(dof[0], dof[0] + len(dof)) if contiguous else dof
        self._before = (np.zeros(m.nq), np.zeros(m.nv), np.zeros(m.na))

    def advance(self, tau: FloatArray, dt: float, substeps: int) -> None:
        """``substeps`` MuJoCo steps of ``dt / substeps`` [s] with ``tau`` (nv,) [N m] held;
        the first only re-runs the acceleration stage for the new torque (bitwise
        ``mj_step``).

        Raises:
            SimulationDiverged: The state became non-finite (it is restored first).
        """
        m, d = self.m, self.d
        m.opt.timestep = dt / substeps
        qpos, qvel, act = d.qpos, d.qvel, d.act
        before_q, before_v, before_act = self._before
        np.copyto(before_q, qpos)
        np.copyto(before_v, qvel)
        np.copyto(before_act, act)
        time = d.time
        d.qfrc_applied[self._dof] = tau
        mujoco.mj_forwardSkip(m, d, mujoco.mjtStage.mjSTAGE_VEL, 1)  # new torque: acc only
        integrate = _INTEGRATORS.get(int(m.opt.integrator), mujoco.mj_implicit)
        for i in range(substeps):
            if i:
                mujoco.mj_forward(m, d)
            integrate(m, d)
        if not math.isfinite(float(qpos.sum()) + float(qvel.sum())):
            np.copyto(qpos, before_q)
            np.copyto(qvel, before_v)
            np.copyto(act, before_act)
            d.time = time
            mujoco.mj_forward(m, d)
            raise SimulationDiverged(
                f"plant: a step of {dt:g} s with torque {tau} made MuJoCo's state non-finite "
                "(the torque or the step is too large); the state is kept"
            )
        mujoco.mj_forward(m, d)
