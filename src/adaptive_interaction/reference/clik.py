"""Second-order closed-loop inverse kinematics (CLIK) for 6- and 7-DOF arms.

The tool follows a Cartesian position reference ``x_d(t)`` while its orientation is held at
``R_d``. The joint reference is *integrated* from its own acceleration, so ``q_d``, ``q̇_d``
and ``q̈_d`` are consistent by construction (no finite differences)::

    e  = [x_d − x(q);  log(R_d R(q)ᵀ)]            (world-aligned, [m; rad])
    ė  = [ẋ_d − J_v q̇;  −J_ω q̇]
    q̈  = J⁺ ([ẍ_d; 0] − J̇ q̇ + K_p e + K_d ė) + (I − J⁺ J)(k_p (q_0 − q) − k_d q̇)
    q̇ ← q̇ + q̈ dt,   q ← q ⊕ q̇ dt

``J`` is the tool's world-aligned Jacobian, ``J̇ q̇`` Pinocchio's classical frame acceleration
at ``q̈ = 0``, ``J⁺`` a damped pseudo-inverse (damping only near singularities), and the
null-space term holds a posture ``q_0`` on redundant arms. Joint limits are checked on
every sample.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from .._validation import FloatArray, positive_scalar, vector
from ..errors import InvalidArgument, UnreachableTarget
from ..robot import Robot

#: Tool orientation with its z axis pointing straight down (world −z): a rotation by π
#: about the world x axis. The usual pose for pressing on a table.
TOOL_DOWN = np.diag([1.0, -1.0, -1.0])


class ClosedLoopIK:
    """Pose-tracking joint reference for a spatial arm (position tracked, orientation held).

    Args:
        robot: The robot (its tip frame is the tool).
        orientation: Held tool orientation ``R_d`` (3×3, world); default :data:`TOOL_DOWN`.
        posture: Null-space posture ``q_0``; default the robot's reference posture.
        bandwidth: Task error bandwidth ω [rad/s]: ``K_p = ω²``, ``K_d = 2ω``.
        posture_gain: Null-space stiffness ``k_p`` [1/s²] (``k_d = 2√k_p``).
        singular_value: Below this smallest singular value of ``J`` the pseudo-inverse is
            damped (and the target counts as singular when it falls below a tenth of it).
        joint_margin: Margin kept from the joint limits [rad].
        held: What of ``R_d`` is held: ``"full"`` (the orientation, 6 task rows),
            ``"axis"`` (only the direction ``a_d = R_d e_k`` of the tool axis ``k``: the
            error ``a × a_d`` on the two directions normal to ``a_d``, 5 rows; the spin about
            it is free: a 5-DOF arm pressing tool-down) or ``"none"`` (the position only,
            3 rows: 3- and 4-DOF spatial arms). Joints beyond the task rows hold the posture
            in the null space.
        tool_axis: ``k`` for ``held="axis"``: the tool frame's axis that ``R_d`` points
            (0, 1, 2 = x, y, z).
        position_axes: The world position axes tracked with ``held="none"``: all three, or
            the two of a planar arm's plane (its out-of-plane row of ``J`` is zero, which a
            3-row task would read as a singularity). A redundant planar arm (3 joints or
            more) keeps its posture in the null space of the two.
    """

    def __init__(
        self,
        robot: Robot,
        orientation: FloatArray | None = None,
        posture: FloatArray | None = None,
        bandwidth: float = 30.0,
        posture_gain: float = 25.0,
        singular_value: float = 0.02,
        joint_margin: float = 0.0,
        held: str = "full",
        tool_axis: int = 2,
        position_axes: tuple[int, ...] = (0, 1, 2),
    ) -> None:
        self.robot = robot
        self.model: pin.Model = robot.model
        self.data: pin.Data = robot.model.createData()
        self.orientation = np.array(TOOL_DOWN if orientation is None else orientation, dtype=float)
        if (
            self.orientation.shape != (3, 3)
            or not np.allclose(self.orientation @ self.orientation.T, np.eye(3), atol=1e-9)
            or np.linalg.det(self.orientation) < 0
        ):
            raise InvalidArgument("orientation", "a 3x3 rotation matrix", self.orientation)
        self.posture = (
            np.array(robot.reference_posture, dtype=float)
            if posture is None
            else vector("posture", posture, robot.nq).copy()
        )
        omega = positive_scalar("bandwidth", bandwidth)
        self.k_p, self.k_d = omega * omega, 2.0 * omega
        self.null_k_p = positive_scalar("posture_gain", posture_gain)
        self.null_k_d = 2.0 * math.sqrt(self.null_k_p)
        self.singular_value = positive_scalar("singular_value", singular_value)
        self.joint_margin = positive_scalar("joint_margin", joint_margin, allow_zero=True)
        self._frame = robot.tip_frame_id
        model = self.model
        self._lower = np.where(
            np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -np.inf
        )
        self._upper = np.where(
            np.isfinite(model.upperPositionLimit), model.upperPositionLimit, np.inf
        )
        # Joints with a meaningful position limit (continuous joints have nq = 2, no limit).
        self._limited = [
            (model.joints[j].idx_q, str(model.names[j]))
            for j in range(1, model.njoints)
            if model.joints[j].nq == 1
            and model.lowerPositionLimit[model.joints[j].idx_q]
            < model.upperPositionLimit[model.joints[j].idx_q]
            < 1e9  # a URDF's empty range (0, 0) is no limit
        ]
        self._zero = np.zeros(model.nv)
        self.held, self.tool_axis = held, tool_axis
        self._rows = _task_rows(held, self.orientation, tool_axis, position_axes)
        self.q = self.posture.copy()
        self.dq = np.zeros(model.nv)

    # ------------------------------------------------------------------ kinematics
    def tip_position(self, q: FloatArray) -> FloatArray:
        """Tool position ``x(q)`` in the world [m], shape (3,)."""
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self._frame].translation.copy()

    def pose_error(self, q: FloatArray, position: FloatArray) -> FloatArray:
        """``[x_d − x(q); log(R_d R(q)ᵀ)]``, shape (6,) [m; rad] (``held="full"``; with
        ``"axis"`` the 5 rows ``[x_d − x; B (a × a_d)]``, with ``"none"`` the 3 of position)."""
        pin.framesForwardKinematics(self.model, self.data, q)
        return self._error(self.data.oMf[self._frame], position)

    def _error(self, placement: pin.SE3, position: FloatArray) -> FloatArray:
        """The held task's error at the tool ``placement`` (module docstring)."""
        if self._rows is None:
            return np.concatenate(
                [
                    position - placement.translation,
                    pin.log3(self.orientation @ placement.rotation.T),
                ]
            )
        axis = placement.rotation[:, self.tool_axis]
        rotation = np.cross(axis, self.orientation[:, self.tool_axis])
        return self._rows @ np.concatenate([position - placement.translation, rotation])

    def _jacobian(self, q: FloatArray) -> FloatArray:
        """The held task's Jacobian (world-aligned tool Jacobian, the held rows)."""
        J = pin.computeFrameJacobian(self.model, self.data, q, self._frame, pin.LOCAL_WORLD_ALIGNED)
        return J if self._rows is None else self._rows @ J

    def _pseudo_inverse(self, J: FloatArray) -> tuple[FloatArray, float]:
        U, singular, Vt = np.linalg.svd(J, full_matrices=False)
        smallest = float(singular[-1])
        threshold = self.singular_value
        damping = 0.0 if smallest >= threshold else threshold**2 * (1 - (smallest / threshold) ** 2)
        inverse = (Vt.T * (singular / (singular**2 + damping))) @ U.T
        return inverse, smallest

    def solve(
        self, q_guess: FloatArray, position: FloatArray, time: float = 0.0, iterations: int = 200
    ) -> FloatArray:
        """Configuration reaching ``position`` with the held orientation (damped Newton with
        the posture in the null space), from ``q_guess``.

        Raises:
            UnreachableTarget: The pose is not reached to 1e-10 or violates a joint limit.
        """
        q = vector("q_guess", q_guess, self.model.nq).copy()
        position = vector("position", position, 3)
        residual = math.inf
        for _ in range(iterations):
            error = self.pose_error(q, position)
            residual = float(np.max(np.abs(error)))
            if residual < 1e-11:
                break
            J = self._jacobian(q)
            J_pinv, _ = self._pseudo_inverse(J)
            null = np.eye(self.model.nv) - J_pinv @ J
            step = J_pinv @ error + 0.1 * null @ pin.difference(self.model, q, self.posture)
            q = self._clamp(pin.integrate(self.model, q, step))
        if residual > 1e-10:
            raise UnreachableTarget(time, position, residual, "no pose with the held orientation")
        self._check_limits(q, time, position)
        return q

    def _clamp(self, q: FloatArray) -> FloatArray:
        """Project single-coordinate joints into their limits (projected Newton)."""
        for index, _ in self._limited:
            q[index] = min(max(q[index], self._lower[index]), self._upper[index])
        return q

    def _check_limits(self, q: FloatArray, time: float, target: FloatArray) -> None:
        margin = self.joint_margin
        for index, name in self._limited:
            if not (self._lower[index] + margin <= q[index] <= self._upper[index] - margin):
                raise UnreachableTarget(
                    time,
                    target,
                    float(q[index]),
                    f"joint {name} at {q[index]:.4f} rad leaves its limits "
                    f"[{self._lower[index]:.4f}, {self._upper[index]:.4f}]",
                )

    # ------------------------------------------------------------------ tracking
    def reset(self, q: FloatArray, dq: FloatArray | None = None) -> None:
        """Start the integrated reference at ``(q, q̇)``."""
        self.q = vector("q", q, self.model.nq).copy()
        self.dq = np.zeros(self.model.nv) if dq is None else vector("dq", dq, self.model.nv).copy()

    def track(
        self,
        position: FloatArray,
        velocity: FloatArray,
        acceleration: FloatArray,
        dt: float,
        time: float = 0.0,
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The joint reference now, ``(q_d, q̇_d, q̈_d)``, then one CLIK step of ``dt``.

        ``q̈_d`` is computed from the task error at the current state, and the state
        advances by semi-implicit Euler, so the next sample satisfies
        ``q̇_d⁺ = q̇_d + q̈_d dt`` and ``q_d⁺ = q_d ⊕ q̇_d⁺ dt``.

        Raises:
            UnreachableTarget: Singular configuration or a joint limit, naming time and target.
        """
        model, data, frame = self.model, self.data, self._frame
        q, dq = self.q, self.dq
        pin.forwardKinematics(model, data, q, dq, self._zero)
        placement = pin.updateFramePlacement(model, data, frame)
        bias = pin.getFrameClassicalAcceleration(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
        J = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)
        twist = J @ dq
        error = self._error(placement, position)
        error_rate = np.concatenate([velocity - twist[:3], -twist[3:]])
        task = np.concatenate([acceleration, np.zeros(3)]) - bias.vector
        if self._rows is not None:
            J, error_rate, task = self._rows @ J, self._rows @ error_rate, self._rows @ task
        task += self.k_p * error + self.k_d * error_rate
        J_pinv, smallest = self._pseudo_inverse(J)
        if smallest < 0.1 * self.singular_value:
            raise UnreachableTarget(time, position, smallest, "kinematic singularity")
        ddq = J_pinv @ task
        if model.nv > J.shape[0]:
            posture = self.null_k_p * pin.difference(model, q, self.posture) - self.null_k_d * dq
            ddq += posture - J_pinv @ (J @ posture)
        self._check_limits(q, time, position)
        self.dq = dq + ddq * dt
        self.q = pin.integrate(model, q, self.dq * dt)
        return q, dq, ddq


#: What :class:`ClosedLoopIK` can hold of the tool orientation.
HELD = ("full", "axis", "none")


def _task_rows(
    held: str, orientation: FloatArray, tool_axis: int, position_axes: tuple[int, ...]
) -> FloatArray | None:
    """Selection of the held task rows from ``[position; rotation]`` (6,): ``None`` for
    all six (``"full"``); position and the two directions normal to ``a_d`` (``"axis"``);
    the ``position_axes`` rows of the position (``"none"``)."""
    if held not in HELD:
        raise InvalidArgument("held", f"one of {HELD}", repr(held))
    axes = tuple(position_axes) if isinstance(position_axes, (tuple, list)) else ()
    if not (
        len(axes) in (2, 3)
        and len(set(axes)) == len(axes)
        and all(not isinstance(a, bool) and a in (0, 1, 2) for a in axes)
    ):
        raise InvalidArgument(
            "position_axes", "2 or 3 distinct world axes from (0, 1, 2)", repr(position_axes)
        )
    if held != "none" and len(axes) != 3:
        raise InvalidArgument(
            "position_axes", 'all three axes unless held="none"', f"{axes} with held={held!r}"
        )
    if held == "full":
        return None
    if held == "none":
        return np.eye(6)[list(axes)]
    if isinstance(tool_axis, bool) or tool_axis not in (0, 1, 2):
        raise InvalidArgument("tool_axis", "a tool frame axis 0, 1 or 2", repr(tool_axis))
    normal_directions = np.linalg.svd(orientation[:, tool_axis][None, :])[2][1:]  # (2, 3)
    rows = np.zeros((5, 6))
    rows[:3, :3] = np.eye(3)
    rows[3:, 3:] = normal_directions
    return rows
