"""Reference generation: Cartesian paths, exciting joint trajectories, inverse kinematics.

The controller tracks a joint reference ``(q_d, q̇_d, q̈_d)``. In contact tasks it comes from
a Cartesian tip reference ``x_d(t) = path(t) + δx_n(t) n`` (the force loop's shift, eq. 19,
along the normal) through inverse kinematics that is exact to machine precision, with
``q̇_d = J⁻¹ ẋ_d`` and ``q̈_d = J⁻¹ (ẍ_d − J̇ q̇_d)`` the derivatives of that exact solution.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import FloatArray, positive_scalar, vector
from ..errors import InvalidArgument, UnreachableTarget
from ..robot import Robot


def quintic_timing(tau: float) -> tuple[float, float, float]:
    """Smooth 0→1 timing law ``s = 10τ³ − 15τ⁴ + 6τ⁵`` and its derivatives in ``τ``.

    Zero velocity and acceleration at both ends; ``τ`` is clipped to ``[0, 1]``.
    """
    if tau <= 0.0:
        return 0.0, 0.0, 0.0
    if tau >= 1.0:
        return 1.0, 0.0, 0.0
    t2 = tau * tau
    s = t2 * tau * (10.0 - 15.0 * tau + 6.0 * t2)
    ds = 30.0 * t2 * (1.0 - 2.0 * tau + t2)
    dds = 60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2)
    return s, ds, dds


@dataclass(frozen=True)
class LinearPath:
    """Straight tip path from ``start`` to ``end`` with quintic timing.

    The tip holds ``start`` for ``t < delay``, moves during ``duration`` and then holds ``end``.

    Attributes:
        start: Start point, shape (3,) [m], world frame.
        end: End point, shape (3,) [m].
        duration: Duration of the motion [s], > 0.
        delay: Time spent at ``start`` before moving [s], >= 0.
    """

    start: FloatArray
    end: FloatArray
    duration: float
    delay: float = 0.0

    def __init__(
        self, start: ArrayLike, end: ArrayLike, duration: float, delay: float = 0.0
    ) -> None:
        object.__setattr__(self, "start", vector("start", start, 3).copy())
        object.__setattr__(self, "end", vector("end", end, 3).copy())
        object.__setattr__(self, "duration", positive_scalar("duration", duration))
        object.__setattr__(self, "delay", positive_scalar("delay", delay, allow_zero=True))

    def sample(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Position [m], velocity [m/s] and acceleration [m/s²] at time ``t`` [s], each (3,)."""
        s, ds, dds = quintic_timing((t - self.delay) / self.duration)
        delta = self.end - self.start
        return (
            self.start + s * delta,
            (ds / self.duration) * delta,
            (dds / self.duration**2) * delta,
        )


@dataclass(frozen=True)
class JointMove:
    """Joint-space rest-to-rest move from ``start`` to ``end`` with quintic timing.

    Attributes:
        start: Initial configuration, shape (nq,) [rad].
        end: Final configuration, shape (nq,) [rad].
        duration: Duration [s], > 0.
        model: For configuration spaces that are not vector spaces (continuous joints,
            ``nq != nv``): the move is then ``start ⊕ s(t) (end ⊖ start)``.
    """

    start: FloatArray
    end: FloatArray
    duration: float
    model: pin.Model | None = None

    def sample(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(q, q̇, q̈)`` at time ``t`` [s], shapes (nq,), (nv,), (nv,)."""
        s, ds, dds = quintic_timing(t / self.duration)
        if self.model is None:
            delta = self.end - self.start
            q = self.start + s * delta
        else:
            delta = pin.difference(self.model, self.start, self.end)
            q = pin.integrate(self.model, self.start, s * delta)
        return q, (ds / self.duration) * delta, (dds / self.duration**2) * delta


class JointTrajectory(Protocol):
    """A joint reference over ``[0, duration]``; ``posture`` is where it starts."""

    @property
    def duration(self) -> float: ...

    @property
    def posture(self) -> FloatArray: ...

    @property
    def final_posture(self) -> FloatArray: ...

    def sample(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]: ...


@dataclass(frozen=True)
class RestToRestTour:
    """Rest-to-rest joint moves through ``waypoints``, dwelling ``dwell`` seconds at each.

    At rest the tracking error of the adaptive law (8) only sees the gravity torque, so a
    tour of static poses identifies the gravity parameters the contact task relies on.

    Attributes:
        waypoints: Configurations, shape (K, nq) [rad]; the tour starts at the first.
        move_duration: Duration of each move [s].
        dwell: Rest at each waypoint [s].
    """

    waypoints: FloatArray
    move_duration: float
    dwell: float
    model: pin.Model | None = None

    @property
    def posture(self) -> FloatArray:
        return self.waypoints[0]

    @property
    def final_posture(self) -> FloatArray:
        return self.waypoints[-1]

    @property
    def duration(self) -> float:
        return self.dwell + (len(self.waypoints) - 1) * (self.move_duration + self.dwell)

    def sample(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(q, q̇, q̈)`` at time ``t`` [s], each (nv,)."""
        period = self.move_duration + self.dwell
        local = t - self.dwell
        if local <= 0.0:
            nv = self.model.nv if self.model is not None else self.waypoints.shape[1]
            return self.waypoints[0].copy(), np.zeros(nv), np.zeros(nv)
        index = min(int(local // period), len(self.waypoints) - 2)
        move = JointMove(
            self.waypoints[index], self.waypoints[index + 1], self.move_duration, self.model
        )
        return move.sample(local - index * period)


@dataclass(frozen=True)
class TrajectorySequence:
    """Joint trajectories played one after the other (each must start where the last ends)."""

    parts: tuple[JointTrajectory, ...]

    @property
    def posture(self) -> FloatArray:
        return self.parts[0].posture

    @property
    def final_posture(self) -> FloatArray:
        return self.parts[-1].final_posture

    @property
    def duration(self) -> float:
        return float(sum(part.duration for part in self.parts))

    def sample(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(q, q̇, q̈)`` at time ``t`` [s], each (nv,)."""
        for part in self.parts[:-1]:
            if t < part.duration:
                return part.sample(t)
            t -= part.duration
        return self.parts[-1].sample(t)


@dataclass(frozen=True)
class ExcitingTrajectory:
    """Joint trajectory for parameter identification: a windowed sum of sines about a posture.

    ``q(t) = q0 + w(t) Σ_k a_k sin(ω_k t + φ_k)`` with the window
    ``w(t) = sin⁴(π t / T)``, so the trajectory starts and ends at ``q0`` at rest with zero
    acceleration (it joins the contact task smoothly). Several incommensurate frequencies
    per joint make ``∫ Yᵀ Y dt`` well conditioned (persistent excitation, eq. 12).

    Attributes:
        posture: ``q0``, shape (nq,) [rad].
        amplitudes: ``a``, shape (nv, K) [rad].
        frequencies: ``ω``, shape (nv, K) [rad/s].
        phases: ``φ``, shape (nv, K) [rad].
        duration: ``T`` [s].
        model: Set when ``nq != nv``: ``q = q0 ⊕ w(t) Σ …`` (Pinocchio's integrate).
    """

    posture: FloatArray
    amplitudes: FloatArray
    frequencies: FloatArray
    phases: FloatArray
    duration: float
    model: pin.Model | None = None

    @property
    def final_posture(self) -> FloatArray:
        """Where the trajectory ends (``q0``: the window closes)."""
        return self.posture

    def sample(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(q, q̇, q̈)`` at time ``t`` [s], each (nv,)."""
        T = self.duration
        tc = min(max(t, 0.0), T)
        c = math.pi / T
        s_, c_ = math.sin(c * tc), math.cos(c * tc)
        w = s_**4
        dw = 4.0 * s_**3 * c_ * c
        ddw = (12.0 * s_**2 * c_**2 - 4.0 * s_**4) * c * c
        arg = self.frequencies * tc + self.phases
        sin_, cos_ = np.sin(arg), np.cos(arg)
        f = np.sum(self.amplitudes * sin_, axis=1)
        df = np.sum(self.amplitudes * self.frequencies * cos_, axis=1)
        ddf = -np.sum(self.amplitudes * self.frequencies**2 * sin_, axis=1)
        offset = w * f
        q = (
            self.posture + offset
            if self.model is None
            else pin.integrate(self.model, self.posture, offset)
        )
        return q, dw * f + w * df, ddw * f + 2.0 * dw * df + w * ddf

    @classmethod
    def random(
        cls,
        posture: ArrayLike,
        duration: float,
        amplitude: float = 0.5,
        base_frequency: float = 1.0,
        harmonics: int = 3,
        seed: int = 0,
        model: pin.Model | None = None,
    ) -> ExcitingTrajectory:
        """A reproducible exciting trajectory about ``posture``.

        Args:
            posture: ``q0``, shape (nv,) [rad].
            duration: ``T`` [s], > 0.
            amplitude: Bound on the sum of amplitudes per joint [rad], > 0.
            base_frequency: Lowest frequency [rad/s]; others are scaled by ``√2, √3, …``.
            harmonics: Number of sines per joint, >= 1.
            seed: Seed of the phases.
            model: Needed when ``nq != nv`` (continuous joints): the posture is then a
                configuration and the sines act in the tangent space.
        """
        q0 = vector("posture", posture, model.nq if model is not None else np.size(posture))
        if q0.ndim != 1 or q0.size == 0:
            raise InvalidArgument("posture", "a non-empty configuration vector", q0)
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise InvalidArgument("seed", "an integer >= 0", repr(seed))
        positive_scalar("duration", duration)
        positive_scalar("amplitude", amplitude)
        positive_scalar("base_frequency", base_frequency)
        if not isinstance(harmonics, int) or harmonics < 1:
            raise InvalidArgument("harmonics", "an integer >= 1", repr(harmonics))
        nv = q0.shape[0] if model is None else model.nv
        rng = np.random.default_rng(seed)
        ratios = np.sqrt(np.arange(1, harmonics * nv + 1, dtype=float)).reshape(nv, harmonics)
        frequencies = base_frequency * ratios
        amplitudes = np.full((nv, harmonics), amplitude / harmonics)
        phases = rng.uniform(0.0, 2.0 * math.pi, size=(nv, harmonics))
        return cls(q0, amplitudes, frequencies, phases, float(duration), model)


def exciting_trajectory(
    robot: Robot,
    duration: float,
    posture: ArrayLike | None = None,
    margin: float = 0.1,
    max_amplitude: float = 0.8,
    base_frequency: float = 1.0,
    harmonics: int = 3,
    seed: int = 0,
) -> ExcitingTrajectory:
    """An exciting finite Fourier series for any robot, inside its joint limits.

    Each joint gets ``harmonics`` sines whose amplitudes sum to
    ``a_j = min(max_amplitude, d_j − margin)``, with ``d_j`` the distance from the posture
    to the nearer limit of joint ``j`` (unlimited joints: ``max_amplitude``). Since
    ``|w(t) Σ_k a_jk sin(…)| ≤ a_j``, the trajectory stays ``margin`` inside every limit
    at all times (not only at samples).

    Args:
        robot: The robot (its model's position limits are used).
        duration: ``T`` [s], > 0.
        posture: ``q0`` (nq,); default the middle of the limits (the robot's reference
            posture on unlimited joints).
        margin: Clearance from the limits [rad or m], >= 0.
        max_amplitude: Cap on the per-joint amplitude [rad or m], > 0.
        base_frequency, harmonics, seed: As in :meth:`ExcitingTrajectory.random`.

    Raises:
        InvalidArgument: The posture is closer than ``margin`` to a limit.
    """
    if not isinstance(robot, Robot):
        raise InvalidArgument("robot", "an adaptive_interaction.Robot", type(robot).__name__)
    model = robot.model
    margin = positive_scalar("margin", margin, allow_zero=True)
    max_amplitude = positive_scalar("max_amplitude", max_amplitude)
    lower = np.asarray(model.lowerPositionLimit, dtype=float)
    upper = np.asarray(model.upperPositionLimit, dtype=float)
    vector_q = model.nq == model.nv
    limited = np.isfinite(lower) & np.isfinite(upper) & (upper - lower < 1e3)
    if posture is None:
        q0 = np.array(robot.reference_posture, dtype=float)
        single = np.zeros(model.nq, dtype=bool)  # coordinates of one-coordinate joints
        for j in range(1, model.njoints):
            if model.joints[j].nq == 1:
                single[model.joints[j].idx_q] = True
        q0 = np.where(limited & single, 0.5 * (lower + upper), q0)
    else:
        q0 = vector("posture", posture, model.nq)
    amplitudes = np.full(model.nv, max_amplitude)
    if vector_q:
        distance = np.where(limited, np.minimum(q0 - lower, upper - q0), np.inf)
        if np.any(distance <= margin):
            joint = int(np.argmin(distance))
            raise InvalidArgument(
                "posture",
                f"a posture more than margin = {margin} inside the limits",
                f"joint {joint} at {q0[joint]:.4g} in [{lower[joint]:.4g}, {upper[joint]:.4g}]",
            )
        amplitudes = np.minimum(amplitudes, distance - margin)
    else:
        # Continuous joints (nq != nv): limit the revolute ones that have finite limits.
        for j in range(1, model.njoints):
            joint = model.joints[j]
            if joint.nq == joint.nv == 1:
                i, v = joint.idx_q, joint.idx_v
                if limited[i]:
                    d = min(q0[i] - lower[i], upper[i] - q0[i])
                    if d <= margin:
                        raise InvalidArgument(
                            "posture", f"joint {j} more than {margin} inside its limits", q0[i]
                        )
                    amplitudes[v] = min(amplitudes[v], d - margin)
    trajectory = ExcitingTrajectory.random(
        q0,
        duration,
        amplitude=1.0,
        base_frequency=base_frequency,
        harmonics=harmonics,
        seed=seed,
        model=None if vector_q else model,
    )
    return dataclasses.replace(trajectory, amplitudes=trajectory.amplitudes * amplitudes[:, None])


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
        if robot.nq != robot.nv:
            raise InvalidArgument("robot", "a robot with nq == nv for exact IK", f"nq={robot.nq}")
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
        for _ in range(self.max_iterations):
            # computeFrameJacobian runs the forward kinematics and updates data.oMf[frame].
            J = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)[rows]
            error = target[rows] - data.oMf[frame].translation[rows]
            residual = float(np.max(np.abs(error)))
            if residual <= self.tolerance:
                return q, J
            J_inverse = _inverse(J)
            if J_inverse is None:
                break
            q += J_inverse @ error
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
        if J_inverse is None or 1.0 / np.linalg.norm(J_inverse) < self.min_singular_value:
            raise UnreachableTarget(
                time, data.oMf[frame].translation.copy(), 0.0, "kinematic singularity"
            )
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


def _inverse(matrix: FloatArray) -> FloatArray | None:
    """Inverse of a small square matrix, or ``None`` if it is singular.

    Closed-form (adjugate) for 1×1 to 3×3, where ``np.linalg.inv``'s fixed overhead
    (~3 µs) would dominate the reference step; LAPACK otherwise.
    """
    n = matrix.shape[0]
    if n == 2:
        (a, b), (c, d) = matrix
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
    if n == 1:
        return None if matrix[0, 0] == 0.0 else np.array([[1.0 / matrix[0, 0]]])
    try:
        return np.asarray(np.linalg.inv(matrix), dtype=np.float64)
    except np.linalg.LinAlgError:
        return None
