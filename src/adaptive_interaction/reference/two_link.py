"""Closed-form inverse kinematics of a planar two-link arm (the paper's 2-DOF arm).

Two revolute joints about parallel axes ``a`` move the tip in the plane normal to ``a``. In
plane coordinates ``(u, w)`` (the two task axes), with ``θ_i = s q_i`` (``s = ±1``: the
joints' sense against ``u × w``), the links are fixed vectors at ``q = 0``, ``r_1`` (joint 1
to joint 2, length ``L_1``, angle ``φ_1``) and ``r_2`` (joint 2 to the tip, ``L_2``, ``φ_2``):

    x = p_1 + R(θ_1) r_1 + R(θ_1 + θ_2) r_2.

With ``γ = θ_2 + φ_2 − φ_1`` the angle between the links and ``d`` the target's distance
from joint 1, the law of cosines gives ``cos γ = (d² − L_1² − L_2²) / (2 L_1 L_2)``; the sign
of ``γ`` (the elbow's branch) is kept from the start configuration. With ``e = R(α_1) r̂_1
L_1`` and ``f`` the second link's vector now, ``ẋ = J θ̇`` with ``J = [e⊥ + f⊥, f⊥]`` and
``ẍ = J θ̈ − θ̇_1² e − (θ̇_1 + θ̇_2)² f`` (centripetal terms), so

    θ̇ = J⁻¹ ẋ,   θ̈ = J⁻¹ (ẍ + θ̇_1² e + (θ̇_1 + θ̇_2)² f),

the same exact solution and derivatives as :class:`~.ik.InverseKinematics` (Newton), in
about a fifth of its time: no Pinocchio call and no iteration per step, Python floats
throughout. :func:`two_link_ik` builds it only when the model's own forward kinematics
agrees with the closed form at sampled configurations (to 1e-12 m), else returns ``None``.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from .._validation import FloatArray, vector
from ..errors import UnreachableTarget
from ..robot import Robot

#: Largest disagreement with Pinocchio's forward kinematics at which the closed form is
#: used [m]: rounding of a few products of lengths below a metre.
AGREEMENT = 1e-12


class TwoLinkIK:
    """Exact IK of a planar two-link arm in closed form (implements :class:`~.tracker.Tracker`).

    Build it with :func:`two_link_ik`, which checks the geometry against the model.

    Args:
        robot: The two-joint robot (its tip frame is the task frame).
        axes: The two world axes of the task plane (e.g. ``(0, 2)``: x and z).
        sense: ``s = ±1``, the joints' rotation sense against ``u × w``.
        origin: Joint 1's position in the plane ``(u, w)`` [m].
        links: ``(L_1, φ_1, L_2, φ_2)`` [m, rad, m, rad] at ``q = 0``.
        min_singular_value: Below this the task Jacobian counts as singular [m/rad], as in
            :class:`~.ik.InverseKinematics`.
    """

    def __init__(
        self,
        robot: Robot,
        axes: tuple[int, int],
        sense: float,
        origin: tuple[float, float],
        links: tuple[float, float, float, float],
        min_singular_value: float = 1e-4,
    ) -> None:
        self.robot, self.axes, self.sense = robot, axes, sense
        self.origin, self.links = origin, links
        self.min_singular_value = min_singular_value
        self.model: pin.Model = robot.model
        self.data: pin.Data = robot.model.createData()
        self.reset(robot.reference_posture)

    def tip_position(self, q: FloatArray) -> FloatArray:
        """Tip position ``x(q)`` in the world [m], shape (3,) (Pinocchio's kinematics)."""
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self.robot.tip_frame_id].translation.copy()

    def reset(self, q: FloatArray) -> None:
        """Start tracking at ``q`` (at rest): its elbow branch is kept."""
        self._q = vector("q", q, 2).copy()
        self._dq = np.zeros(2)
        self._ddq = np.zeros(2)

    def solve(self, q_guess: FloatArray, target: FloatArray, time: float = 0.0) -> FloatArray:
        """The configuration on ``q_guess``'s elbow branch whose tip reaches ``target``.

        Raises:
            UnreachableTarget: The target is out of reach (or at the reach's boundary).
        """
        q_guess = vector("q_guess", q_guess, 2)
        target = vector("target", target, 3)
        return np.array(self._angles(q_guess.tolist(), target.tolist(), time)[0])

    def _angles(
        self, guess: list[float], target: list[float], time: float
    ) -> tuple[list[float], float, float]:
        """``(q, α_1, γ)``: the joint angles nearest ``guess`` (branch and turn), link 1's
        absolute angle and the angle between the links [rad]."""
        l1, phi1, l2, phi2 = self.links
        s = self.sense
        u = target[self.axes[0]] - self.origin[0]
        w = target[self.axes[1]] - self.origin[1]
        cos_gamma = (u * u + w * w - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
        if not -1.0 < cos_gamma < 1.0:
            distance = math.hypot(u, w)  # the residual: how far outside the annulus [m]
            residual = max(distance - (l1 + l2), abs(l1 - l2) - distance, 0.0)
            raise UnreachableTarget(time, np.array(target), residual, "out of reach")
        branch = math.sin(s * guess[1] + phi2 - phi1)
        gamma = math.copysign(math.acos(cos_gamma), branch)
        alpha1 = math.atan2(w, u) - math.atan2(l2 * math.sin(gamma), l1 + l2 * math.cos(gamma))
        q0, q1 = s * (alpha1 - phi1), s * (gamma - phi2 + phi1)
        turn = 2.0 * math.pi  # the turn nearest the guess, per joint
        q = [
            q0 + turn * round((guess[0] - q0) / turn),
            q1 + turn * round((guess[1] - q1) / turn),
        ]
        return q, alpha1, gamma

    def track(
        self,
        position: FloatArray,
        velocity: FloatArray,
        acceleration: FloatArray,
        dt: float,
        time: float = 0.0,
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The joint reference ``(q_d, q̇_d, q̈_d)`` for the tip reference now (closed form).

        Raises:
            UnreachableTarget: Out of reach, or the Jacobian is singular.
        """
        q, alpha1, gamma = self._angles(self._q.tolist(), position.tolist(), time)
        (l1, _, l2, _), s, (a, b) = self.links, self.sense, self.axes
        e_u, e_w = l1 * math.cos(alpha1), l1 * math.sin(alpha1)
        f_u, f_w = l2 * math.cos(alpha1 + gamma), l2 * math.sin(alpha1 + gamma)
        det = e_u * f_w - e_w * f_u  # det J = L_1 L_2 sin γ
        frobenius = math.sqrt((e_w + f_w) ** 2 + (e_u + f_u) ** 2 + f_w * f_w + f_u * f_u)
        # Smallest singular value ≥ |det| / ‖J‖_F (σ_min σ_max = |det|, σ_max ≤ ‖J‖_F).
        if abs(det) < self.min_singular_value * frobenius:
            raise UnreachableTarget(time, position.copy(), 0.0, "kinematic singularity")
        v, dv = velocity.tolist(), acceleration.tolist()  # (NumPy scalars cost ~10× more)
        v_u, v_w = v[a], v[b]
        dtheta1 = (f_u * v_u + f_w * v_w) / det
        dtheta2 = -((e_u + f_u) * v_u + (e_w + f_w) * v_w) / det
        c1, c2 = dtheta1 * dtheta1, (dtheta1 + dtheta2) ** 2
        r_u = dv[a] + c1 * e_u + c2 * f_u
        r_w = dv[b] + c1 * e_w + c2 * f_w
        ddtheta1 = (f_u * r_u + f_w * r_w) / det
        ddtheta2 = -((e_u + f_u) * r_u + (e_w + f_w) * r_w) / det
        self._q = np.array(q)
        self._dq = np.array([s * dtheta1, s * dtheta2])
        self._ddq = np.array([s * ddtheta1, s * ddtheta2])
        return self._q, self._dq, self._ddq


def two_link_ik(robot: Robot, axes: tuple[int, ...]) -> TwoLinkIK | None:
    """The closed-form IK of ``robot`` on the task ``axes``, or ``None`` where it does not apply.

    It applies to two revolute joints (one coordinate each) whose axes are parallel to the
    world axis missing from ``axes``: the geometry read at ``q = 0`` is then checked
    against Pinocchio's forward kinematics at 20 configurations spread over the circle.
    """
    model = robot.model
    if robot.nq != 2 or robot.nv != 2 or len(axes) != 2:
        return None
    data = model.createData()
    pin.forwardKinematics(model, data, np.zeros(2))
    pin.updateFramePlacements(model, data)
    normal = np.zeros(3)
    normal[3 - axes[0] - axes[1]] = 1.0
    # Each joint's axis in the world: the angular part of its Jacobian column.
    jacobian = pin.computeJointJacobians(model, data, np.zeros(2))[3:]
    world_axes = [jacobian[:, 0], jacobian[:, 1]]
    joint_axis = world_axes[0]
    if not all(np.allclose(np.cross(axis, normal), 0.0, atol=1e-12) for axis in world_axes):
        return None
    if float(world_axes[0] @ world_axes[1]) < 0.0:
        return None  # anti-parallel joints: θ_2 would change sense
    u_axis, w_axis = np.eye(3)[axes[0]], np.eye(3)[axes[1]]
    sense = 1.0 if float(np.cross(u_axis, w_axis) @ joint_axis) > 0.0 else -1.0
    p1, p2 = data.oMi[1].translation, data.oMi[2].translation
    tip = data.oMf[robot.tip_frame_id].translation
    r1, r2 = (p2 - p1)[list(axes)], (tip - p2)[list(axes)]
    links = (
        float(np.hypot(*r1)),
        float(math.atan2(r1[1], r1[0])),
        float(np.hypot(*r2)),
        float(math.atan2(r2[1], r2[0])),
    )
    if min(links[0], links[2]) <= 0.0:
        return None
    ik = TwoLinkIK(
        robot, (axes[0], axes[1]), sense, (float(p1[axes[0]]), float(p1[axes[1]])), links
    )
    for angle in np.linspace(-math.pi, math.pi, 20, endpoint=False):
        q = np.array([angle, 0.7 - 1.3 * angle])
        x = ik.tip_position(q)
        try:
            closed = ik.solve(q, x)
        except UnreachableTarget:
            continue  # a folded configuration (γ = 0, π) has no branch to keep
        if (
            np.max(np.abs(closed - q)) > 1e-9
            or np.max(np.abs(ik.tip_position(closed) - x)) > AGREEMENT
        ):
            return None
    return ik
