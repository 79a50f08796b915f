"""MuJoCo's joint friction law, as a velocity scale for the controller's smooth sign.

MuJoCo's ``frictionloss`` is a soft constraint, not a stick: with the constraint's
regulariser ``R_j`` (from ``solimpfriction`` and the DOF's inverse inertia at the reference
configuration, ``dof_invweight0``) and its reference acceleration ``a_ref = −b_j v`` (``b_j =
2 / (d_max τ)`` from ``solreffriction``), the friction force while it is below its bound
solves ``f = −R_j⁻¹ (J a − a_ref)``, so at steady sliding (``a = 0``)

    f = −(b_j / R_j) v,   |f| ≤ F_c,j,

a stiff viscous law that saturates at ``F_c,j`` from the velocity ``v_j = F_c,j R_j / b_j``.
Its smooth-sign equivalent, with the same slope at rest and the same bound, is
``F_c,j tanh(v / v_j)``: ``v_j`` is the plant's ``v_c`` per joint. On the xArm7 with
MuJoCo's default ``solreffriction`` (0.02 s, 1) and ``solimpfriction`` (0.9, 0.95) it is
3.5e-3 rad/s for the shoulder and elbow pitch joints and 0.1–7.7 rad/s for the others
(light links: large inverse inertia, a soft constraint); measured: a joint of the xArm7 at
rest under half its ``F_c`` creeps at 1.7e-3 rad/s (shoulder) and 0.23 rad/s (last wrist
joint), as ``f = (F + b/R) v`` with the joint's damping ``F`` predicts.
"""

from __future__ import annotations

import mujoco
import numpy as np

from ..._validation import FloatArray

#: ``v_c`` of a DOF without ``frictionloss`` [rad/s]: the regressor's default (the value
#: only matters if its Coulomb estimate adapts away from zero).
DEFAULT_COULOMB_VELOCITY = 0.01


def friction_velocity_scale(model: mujoco.MjModel, dofs: np.ndarray) -> FloatArray:
    """``v_j = F_c,j R_j / b_j`` of MuJoCo's friction constraints (see the module), per DOF.

    Args:
        model: The compiled MuJoCo model.
        dofs: MuJoCo's DOF index of each Pinocchio velocity coordinate, shape (nv,).

    Returns:
        The velocity scale per Pinocchio DOF, shape (nv,) [rad/s]
        (:data:`DEFAULT_COULOMB_VELOCITY` where the DOF has no ``frictionloss``).
    """
    data = mujoco.MjData(model)
    data.qvel[:] = 1.0  # a_ref = −b v: read b from the unit velocity
    mujoco.mj_forward(model, data)
    scale = np.full(len(dofs), DEFAULT_COULOMB_VELOCITY)
    friction_rows = data.efc_type[: data.nefc] == int(mujoco.mjtConstraint.mjCNSTR_FRICTION_DOF)
    by_dof = {int(data.efc_id[i]): i for i in np.flatnonzero(friction_rows)}
    for k, dof in enumerate(dofs):
        row = by_dof.get(int(dof))
        if row is None:
            continue
        damping = -float(data.efc_aref[row]) / float(data.efc_vel[row])  # b_j [1/s]
        scale[k] = float(model.dof_frictionloss[dof]) * float(data.efc_R[row]) / damping
    return scale
