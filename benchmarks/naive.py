"""The hand-written baseline the benchmarks compare the library's step with."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from adaptive_interaction import Gains, Regressor


class NaiveController:
    """The step a user would transcribe by hand from the paper, kept as a speed baseline.

    Three regressor calls (gravity and inertia, then the Coriolis term by polarisation),
    the augmented regressor by ``np.hstack``, NumPy temporaries everywhere. It computes
    the same torque as :class:`AdaptiveInteractionController` in the free phase.
    """

    def __init__(self, regressor: Regressor, gains: Gains) -> None:
        robot = regressor.robot
        self.model, self.data = robot.model, robot.model.createData()
        self.tip = robot.tip_frame_id
        self.rows = [0, 1, 2] if "fy" in robot.wrench else [0, 2]
        self.k_d = np.asarray(gains.k_d, dtype=float)
        self.lam = np.asarray(gains.lam, dtype=float)
        self.regressor = regressor
        self.theta = np.concatenate([regressor.true_parameters(), np.zeros(len(self.rows))])
        self.k = np.concatenate(
            [
                np.broadcast_to(gains.k_pi, regressor.n_params),
                np.broadcast_to(gains.k_h, len(self.rows)),
            ]
        )

    def step(
        self,
        q: np.ndarray,
        dq: np.ndarray,
        q_d: np.ndarray,
        dq_d: np.ndarray,
        ddq_d: np.ndarray,
        dt: float,
    ) -> np.ndarray:
        m, d = self.model, self.data
        e = pin.difference(m, q, q_d)
        de = dq_d - dq
        sigma = de + self.lam * e
        dq_r = dq_d + self.lam * e
        ddq_r = ddq_d + self.lam * de
        zero = np.zeros(m.nv)
        Y = pin.computeJointTorqueRegressor(m, d, q, zero, ddq_r).copy()
        Y += 0.25 * pin.computeJointTorqueRegressor(m, d, q, dq + dq_r, zero)
        Y -= 0.25 * pin.computeJointTorqueRegressor(m, d, q, dq - dq_r, zero)
        extra = []
        if self.regressor.viscous_friction:
            extra.append(np.diag(dq_r))
        if self.regressor.armature:
            extra.append(np.diag(ddq_r))
        if self.regressor.coulomb_friction:
            extra.append(np.diag(np.tanh(dq_r / self.regressor.coulomb_velocity)))
        J = pin.computeFrameJacobian(m, d, q, self.tip, pin.LOCAL_WORLD_ALIGNED)
        Y_a = np.hstack([Y, *extra, J[self.rows].T])
        self.theta = self.theta + dt * (Y_a.T @ sigma) / self.k
        return Y_a @ self.theta + self.k_d * sigma
