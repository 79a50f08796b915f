"""Your own control loop around ``ctrl.step`` on the paper's 2-DOF arm (bundled URDF).

The plant is Pinocchio's forward dynamics (``pinocchio.aba``, which includes the rotor
inertia ``model.armature``) plus the URDF's viscous friction, integrated by semi-implicit
Euler at the control rate. The reference is a joint-space sinusoid. At ``T_CONTACT`` the
tip starts pushing on the environment with a constant force and the controller switches to
the contact phase (law 15: ``π̂`` frozen, only ``ĥ`` adapts), which estimates that force
without a force sensor.

    python examples/paper_arm_loop.py
"""

import numpy as np
import pinocchio as pin

import adaptive_interaction as ai

robot = ai.load_robot("paper_2dof")
model, data = robot.model, robot.model.createData()
ctrl = ai.AdaptiveInteractionController(
    ai.Regressor(robot),
    wrench=("fx", "fz"),  # estimated components [N], world-aligned, at the tip
    gains=ai.Gains(k_d=10.0, lam=10.0, k_h=5e-4),  # Table 3 of the paper
)

DT = 1e-3  # control and plant period [s] (1 kHz)
DURATION, T_CONTACT = 6.0, 2.0  # [s]
Q0 = np.array([0.3, -1.2])  # centre of the sinusoid [rad]
AMPLITUDE = np.array([0.2, 0.3])  # [rad]
OMEGA = 2 * np.pi * 0.25  # [rad/s]: a 4 s period
H_CONTACT = np.array([0.3, 0.0, 0.8, 0.0, 0.0, 0.0])  # wrench the tip exerts [N, N m]


def reference(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q_d [rad], q̇_d [rad/s], q̈_d [rad/s²] at time t [s]."""
    s, c = np.sin(OMEGA * t), np.cos(OMEGA * t)
    return Q0 + AMPLITUDE * s, AMPLITUDE * OMEGA * c, -AMPLITUDE * OMEGA**2 * s


q, dq = Q0.copy(), AMPLITUDE * OMEGA  # start on the reference: q_d(0), q̇_d(0)
errors = []
for k in range(round(DURATION / DT)):
    t = k * DT
    q_d, dq_d, ddq_d = reference(t)
    if t >= T_CONTACT and ctrl.phase != ai.Phase.CONTACT:
        ctrl.phase = "contact"  # law (15): the wrench estimate adapts, π̂ is held
    tau = ctrl.step(q, dq, q_d, dq_d, ddq_d, DT)  # [N m]; a buffer, read before next step
    h = H_CONTACT if t >= T_CONTACT else np.zeros(6)
    J = pin.computeFrameJacobian(model, data, q, robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED)
    u = tau - model.damping * dq - J.T @ h  # eq. (1): B q̈ + C q̇ + F q̇ + g = u − Jᵀ h
    ddq = pin.aba(model, data, q, dq, u)  # [rad/s²]
    dq = dq + DT * ddq  # semi-implicit Euler: velocity first, then position
    q = pin.integrate(model, q, DT * dq)
    errors.append(np.max(np.abs(q - reference(t + DT)[0])))

h_hat = ctrl.h_hat
print(
    f"estimated tip force [N]: fx = {h_hat[0]:.4f}, fz = {h_hat[2]:.4f} "
    f"(true {H_CONTACT[0]:.4f}, {H_CONTACT[2]:.4f})"
)
print(f"max joint error over the last second [rad]: {max(errors[-1000:]):.3e}")
print(f"final joint error [rad]: {errors[-1]:.3e}")
