"""The same loop as ``paper_arm_loop.py`` on the UR5 (6-DOF, example-robot-data URDF),
with the default controller: ``AdaptiveInteractionController(Regressor(robot))``, i.e.
gains scaled to the robot's inertia (``ai.Gains.for_robot``: ``K_D = 20 /s · diag(B)``, so
``K_D dt / B_jj = 0.02`` on every joint at 1 kHz; the paper's Table 3, ``ai.Gains.paper()``,
diverges on light wrists) and the robot's default wrench (the three forces at the tool).

The plant is ``pinocchio.aba`` (with the rotor inertia ``model.armature``) plus the URDF's
viscous friction, semi-implicit Euler at the control rate; the reference a joint-space
sinusoid. At ``T_CONTACT`` the tool starts pushing
with a constant force and the controller switches to the contact phase (law 15).

    python examples/ur5_loop.py
"""

import numpy as np
import pinocchio as pin

import adaptive_interaction as ai

robot = ai.load_robot("ur5")
model, data = robot.model, robot.model.createData()
ctrl = ai.AdaptiveInteractionController(ai.Regressor(robot))  # default: Gains.for_robot

DT = 1e-3  # control and plant period [s] (1 kHz)
DURATION, T_CONTACT = 6.0, 2.0  # [s]
# Centre of the sinusoid [rad]: elbow up, wrist down. (The reference posture, q = 0, is the
# stretched arm, where S J is nearly singular and the force is poorly observable.)
Q0 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])
AMPLITUDE = np.full(model.nv, 0.2)  # [rad]
OMEGA = 2 * np.pi * 0.25  # [rad/s]: a 4 s period
H_CONTACT = np.array([2.0, 0.0, 5.0, 0.0, 0.0, 0.0])  # wrench the tool exerts [N, N m]


def reference(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q_d [rad], q̇_d [rad/s], q̈_d [rad/s²] at time t [s]."""
    s, c = np.sin(OMEGA * t), np.cos(OMEGA * t)
    return Q0 + AMPLITUDE * s, AMPLITUDE * OMEGA * c, -AMPLITUDE * OMEGA**2 * s


# The explicit velocity step below is stable while DT · λ_max(B⁻¹ F) < 2. Another URDF's
# friction can be stiffer (Tiago's wrist: 4.4 at 1 kHz): this loop then diverges, and the
# library's plant, which takes the friction implicitly, is the one to use.
rate, joint = ai.simulation.friction_rate(robot, Q0)
if rate * DT >= 2.0:
    raise SystemExit(
        f"{robot.name}: joint {robot.joint_names[joint]!r}'s viscous friction is too stiff "
        f"for this loop's explicit step (DT λ_max(B⁻¹ F) = {rate * DT:.3g} >= 2); use "
        "ai.simulation.PinocchioPlant(robot, None, integrator='implicit-euler')"
    )
q, dq = Q0.copy(), AMPLITUDE * OMEGA  # start on the reference: q_d(0), q̇_d(0)
ctrl.check_observability(Q0)  # condition (18): raises ai.errors.NotObservable if S J loses rank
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

f_hat = ctrl.h_hat[:3]
print(
    f"estimated tool force [N]: {np.array2string(f_hat, precision=4)} "
    f"(true {np.array2string(H_CONTACT[:3], precision=4)})"
)
print(f"max joint error over the last second [rad]: {max(errors[-1000:]):.3e}")
print(f"final joint error [rad]: {errors[-1]:.3e}")
