"""The baseline a Franka user writes first, on the same server: a plain Cartesian force law.

``τ = Jᵀ (F_d n + K (x_0 − x) − D ẋ) − D_q q̇`` with libfranka's own Jacobian and tool pose
(the robot adds gravity from its model), pressing ``F_d`` along the table's normal from
the start of ``franka --sim``'s task, holding the other directions with a Cartesian spring
and the orientation with a rotational one. No estimate, no adaptation: the force the joints
exert is commanded open loop, so the joints' dry friction and the model's error reach the
table unregulated. For each set point, prints the true contact force over the last 2 s
of a 7.5 s hold (MuJoCo's, recorded in the server).

    python docs/scripts/franka_baseline.py [FORCE ...]
"""

from __future__ import annotations

import sys

import numpy as np

from adaptive_interaction.live import FrankaConnection, SimulatedFranka
from adaptive_interaction.live.fr3 import franka_robot, franka_task
from adaptive_interaction.live.franka_sim import fr3_urdf, simulated_joint_dynamics
from adaptive_interaction.live.session import start_above, table_center

#: Cartesian stiffness of the tangential directions [N/m] and of the orientation [N m/rad].
STIFFNESS, ROTATIONAL_STIFFNESS = 1500.0, 60.0
#: Cartesian damping [N s/m], rotational [N m s/rad], joint damping [N m s/rad].
DAMPING, ROTATIONAL_DAMPING, JOINT_DAMPING = 80.0, 4.0, 0.5
#: The hold [s]; the force is scored over its last 2 s.
DURATION = 7.5


def press(force: float) -> tuple[float, float]:
    """The true normal force's mean and standard deviation [N] over the last 2 s."""
    robot = franka_robot(fr3_urdf(), joints=simulated_joint_dynamics())
    task = franka_task(robot, force, 20000.0)
    normal = task.task.known_normal
    with SimulatedFranka(start_above(task), table_top=table_center(task)) as sim:
        connection = FrankaConnection(sim.host)
        state = connection.start()
        model = connection.model
        raw = connection.raw_state
        pose = np.array(raw.O_T_EE).reshape(4, 4, order="F")
        x_0, rotation_0 = pose[:3, 3].copy(), pose[:3, :3].copy()
        begin, times = state.time, []
        while state.time - begin < DURATION:
            raw = connection.raw_state
            pose = np.array(raw.O_T_EE).reshape(4, 4, order="F")
            jacobian = np.array(model.zero_jacobian(raw)).reshape(6, 7, order="F")
            twist = jacobian @ state.dq
            tangent = (np.eye(3) - np.outer(normal, normal)) @ (x_0 - pose[:3, 3])
            error = rotation_0 @ pose[:3, :3].T
            angle = 0.5 * np.array(
                [error[2, 1] - error[1, 2], error[0, 2] - error[2, 0], error[1, 0] - error[0, 1]]
            )
            wrench = np.concatenate(
                [
                    force * normal + STIFFNESS * tangent - DAMPING * twist[:3],
                    ROTATIONAL_STIFFNESS * angle - ROTATIONAL_DAMPING * twist[3:],
                ]
            )
            torque = jacobian.T @ wrench - JOINT_DAMPING * state.dq
            connection.write(np.clip(torque, -connection.torque_limit, connection.torque_limit))
            times.append(state.time)
            state = connection.read()
        connection.finish()
        connection.close()
        truth = sim.contact_force()
    hold = truth[truth[:, 0] > truth[-1, 0] - 2.0]
    normal_force = hold[:, 1:] @ normal
    return float(normal_force.mean()), float(normal_force.std())


if __name__ == "__main__":
    for force in [float(value) for value in sys.argv[1:]] or [5.0, 10.0, 20.0]:
        mean, spread = press(force)
        error = 100 * (mean - force) / force
        print(f"| {force:g} N | {mean:.3f} N | {error:+.1f} % | {spread:.3f} N |")
