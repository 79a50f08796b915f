"""Exact position inverse kinematics of the tip (Newton), with its derivatives.

``q̇_d = J⁻¹ ẋ_d`` and ``q̈_d = J⁻¹ (ẍ_d − J̇ q̇_d)`` are the derivatives of the exact solution,
so the joint reference reproduces the Cartesian one to machine precision (planar arms:
the paper's 2-DOF arm on the task axes x, z).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pinocchio as pin

from .._validation import FloatArray, positive_scalar, two_or_more_dofs, vector
from ..errors import InvalidArgument, UnreachableTarget
from ..robot import Robot


class InverseKinematics:
    """Exact position inverse kinematics of the tip frame (Newton) and its derivatives.

    The task is the tip position along ``axes`` (world axes 0, 1, 2 = x, y, z); the number
    of axes must equal the number of joints (square task: the paper's planar arm uses
    ``axes=(0, 2)``). Newton steps from a warm start converge quadratically, to
    ``tolerance`` in one or two iterations along a smooth path.

    Args:
        robot: The robot (its tip frame is the task frame).
        axes: Task axes; default the robot's estimated force axes.
        tolerance: Position residual at which Newton stops [m].
        max_iterations: Newton iteration cap per solve.
        min_singular_value: Below this smallest singular value of the task Jacobian the
            target counts as singular (unreachable) [m/rad].
    """

    def __init__(
        self,
        robot: Robot,
        axes: tuple[int, ...] | None = None,
        tolerance: float = 1e-13,
        max_iterations: int = 20,
        min_singular_value: float = 1e-4,
    ) -> None:
        two_or_more_dofs(robot.name, robot.nv)
        if axes is None:
            axes = tuple(i for i, name in enumerate(("fx", "fy", "fz")) if name in robot.wrench)
        if not all(isinstance(a, (int, np.integer)) for a in axes):
            raise InvalidArgument("axes", "integer position axes from (0, 1, 2)", axes)
        axes = tuple(int(a) for a in axes)
        if (
            len(axes) != robot.nv
            or any(a not in (0, 1, 2) for a in axes)
            or len(set(axes)) != len(axes)
        ):
            raise InvalidArgument(
                "axes", f"{robot.nv} distinct position axes from (0, 1, 2) (square task)", axes
            )
        # Continuous joints (nq = 2: cos, sin) step on their circle (pin.integrate).
        self._vector_q = robot.nq == robot.nv
        self.robot = robot
        self.axes = axes
        self.model: pin.Model = robot.model
        self.data: pin.Data = robot.model.createData()
        self.tolerance = positive_scalar("tolerance", tolerance)
        if (
            isinstance(max_iterations, bool)
            or not isinstance(max_iterations, int)
            or max_iterations < 1
        ):
            raise InvalidArgument("max_iterations", "an integer >= 1", repr(max_iterations))
        self.max_iterations = max_iterations
        self.min_singular_value = positive_scalar("min_singular_value", min_singular_value)
        self._frame = robot.tip_frame_id
        # A slice where the axes allow it ((0, 2) → 0:3:2): basic indexing is a view.
        step = axes[1] - axes[0] if len(axes) > 1 else 1
        regular = step > 0 and all(b - a == step for a, b in itertools.pairwise(axes))
        self._rows: slice | list[int] = (
            slice(axes[0], axes[-1] + 1, step) if regular else list(axes)
        )
        self._zero = np.zeros(robot.nv)
        # The tip's world position: a view of data.oMf that follows every update of it.
        self._tip = self.data.oMf[self._frame].translation
        self.reset(robot.reference_posture)

    def tip_position(self, q: FloatArray) -> FloatArray:
        """Tip position ``x(q)`` in the world [m], shape (3,)."""
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self._frame].translation.copy()

    def solve(self, q_guess: FloatArray, target: FloatArray, time: float = 0.0) -> FloatArray:
        """Configuration whose tip reaches ``target`` on the task axes, from ``q_guess``.

        Raises:
            UnreachableTarget: Newton did not converge or the Jacobian became singular.
        """
        q_guess = vector("q_guess", q_guess, self.robot.nq)
        target = vector("target", target, 3)
        return self._newton(q_guess, target, time)[0]

    def _newton(
        self, q_guess: FloatArray, target: FloatArray, time: float
    ) -> tuple[FloatArray, FloatArray]:
        """Newton iterations; also return the task Jacobian at the solution."""
        model, data, frame, rows = self.model, self.data, self._frame, self._rows
        q = np.array(q_guess, dtype=float)
        residual = math.inf
        goal, axes = np.asarray(target, dtype=float).tolist(), self.axes
        for _ in range(self.max_iterations):
            # computeFrameJacobian runs the forward kinematics and updates data.oMf[frame]
            # (read through the view _tip). The error in Python floats: n is 1 to 3.
            J = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)[rows]
            tip = self._tip.tolist()
            error = [goal[a] - tip[a] for a in axes]
            residual = max(abs(e) for e in error)
            if residual <= self.tolerance:
                return q, J
            J_inverse = _inverse(J)
            if J_inverse is None:
                break
            step = J_inverse @ error
            if self._vector_q:
                q += step
            else:
                q = pin.integrate(model, q, step)
        if residual <= 1e3 * self.tolerance:
            J = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)[rows]
            return q, J
        raise UnreachableTarget(time, target, residual, "Newton did not converge")

    def differential(
        self, q: FloatArray, velocity: FloatArray, acceleration: FloatArray, time: float = 0.0
    ) -> tuple[FloatArray, FloatArray]:
        """Joint velocity and acceleration realising the tip ``velocity``, ``acceleration``.

        ``q̇ = J⁻¹ ẋ``, ``q̈ = J⁻¹ (ẍ − J̇ q̇)``, on the task axes (world-aligned Jacobian of
        the tip, ``J̇ q̇`` from Pinocchio's classical frame acceleration at ``q̈ = 0``).

        Raises:
            UnreachableTarget: The task Jacobian is singular at ``q``.
        """
        J = pin.computeFrameJacobian(
            self.model, self.data, q, self._frame, pin.LOCAL_WORLD_ALIGNED
        )[self._rows]
        return self._differential(q, J, velocity, acceleration, time)

    def _differential(
        self,
        q: FloatArray,
        J: FloatArray,
        velocity: FloatArray,
        acceleration: FloatArray,
        time: float,
    ) -> tuple[FloatArray, FloatArray]:
        model, data, frame, rows = self.model, self.data, self._frame, self._rows
        J_inverse = _inverse(J)
        # Smallest singular value = 1 / ‖J⁻¹‖₂ ≥ 1 / ‖J⁻¹‖_F: a cheap test, conservative by
        # at most √n.
        if J_inverse is None or 1.0 / _frobenius(J_inverse) < self.min_singular_value:
            raise UnreachableTarget(time, self._tip.copy(), 0.0, "kinematic singularity")
        dq = J_inverse @ velocity[rows]
        pin.forwardKinematics(model, data, q, dq, self._zero)
        bias = pin.getFrameClassicalAcceleration(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
        ddq = J_inverse @ (acceleration[rows] - bias.linear[rows])
        return dq, ddq

    def joint_reference(
        self,
        q_guess: FloatArray,
        position: FloatArray,
        velocity: FloatArray,
        acceleration: FloatArray,
        time: float = 0.0,
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(q_d, q̇_d, q̈_d)`` for a tip reference (position, velocity, acceleration)."""
        q, J = self._newton(q_guess, position, time)
        dq, ddq = self._differential(q, J, velocity, acceleration, time)
        return q, dq, ddq

    # ------------------------------------------------------------------ tracking
    def reset(self, q: FloatArray) -> None:
        """Start tracking at the reference ``q`` (at rest): the first Newton guess."""
        self._q = vector("q", q, self.robot.nq).copy()
        self._dq = np.zeros(self.robot.nv)
        self._ddq = np.zeros(self.robot.nv)

    def track(
        self,
        position: FloatArray,
        velocity: FloatArray,
        acceleration: FloatArray,
        dt: float,
        time: float = 0.0,
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The joint reference ``(q_d, q̇_d, q̈_d)`` for the tip reference now.

        Newton starts from the last sample extrapolated over ``dt`` [s]
        (``q + q̇ dt + q̈ dt²/2``), so it converges in one or two iterations.

        Raises:
            UnreachableTarget: Newton did not converge or the Jacobian became singular.
        """
        if self._vector_q:
            guess = self._q + self._dq * dt + (0.5 * dt * dt) * self._ddq
        else:
            step = self._dq * dt + (0.5 * dt * dt) * self._ddq
            guess = pin.integrate(self.model, self._q, step)
        q, dq, ddq = self.joint_reference(guess, position, velocity, acceleration, time)
        self._q, self._dq, self._ddq = q, dq, ddq
        return q, dq, ddq


def _inverse(matrix: FloatArray) -> FloatArray | None:
    """Inverse of a small square matrix, or ``None`` if it is singular.

    Closed form (adjugate) for the task's 2×2 or 3×3 (two or three position axes), where
    ``np.linalg.inv``'s fixed overhead (~3 µs) would dominate the reference step.
    """
    n = matrix.shape[0]
    if n == 2:
        (a, b), (c, d) = matrix.tolist()  # Python floats: NumPy scalars cost ~10× more
        det = a * d - b * c
        if det == 0.0:
            return None
        return np.array([[d, -b], [-c, a]]) / det
    if n == 3:
        cofactor = np.cross(matrix[[1, 2, 0]], matrix[[2, 0, 1]])
        det = float(matrix[0] @ cofactor[0])
        if det == 0.0:
            return None
        return cofactor.T / det
    raise InvalidArgument("axes", "2 or 3 task axes", f"{n}")  # pragma: no cover - checked


def _frobenius(matrix: FloatArray) -> float:
    """``np.linalg.norm(matrix)`` (the Frobenius norm, the same sum of squares) without
    its Python wrapper."""
    flat = matrix.reshape(-1)
    return math.sqrt(float(flat.dot(flat)))
