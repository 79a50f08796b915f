"""What a real robot demands of every command: saturation, a torque-rate limit, and guards.

:class:`CommandLimits` turns the controller's torque into the one that may be sent: clipped
to the joints' torque limits, then its change per cycle limited as libfranka's
``limitRate`` does (``|τ_k − τ_{k−1}| ≤ τ̇_max · Δt``, with the robot's nominal period
``Δt``, not the measured one). :class:`Guards` stop a run whose joints move too fast or
whose tip leaves a box around the task.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validation import FloatArray, positive_scalar, vector
from ..errors import InvalidArgument, SafetyStop
from ..reference import Tracker
from ..simulation import Scenario
from ..simulation.schedule import PhaseSchedule

#: A Franka's joint torque-rate limit [N m/s] (libfranka ``kMaxTorqueRate``).
FRANKA_TORQUE_RATE = 1000.0
#: The default guards: the margin around the task [m], the joint speed [rad/s].
GUARD_MARGIN, GUARD_JOINT_SPEED = 0.15, 1.0


class CommandLimits:
    """Saturation at ``torque_limit`` and the rate limit ``rate`` of the command.

    Args:
        torque_limit: Per-joint torque limit [N m] (nv,), > 0.
        rate: Per-joint limit of the command's rate of change [N m/s], > 0.
        period: The robot's control period [s] the rate is applied over.
    """

    def __init__(self, torque_limit: FloatArray, rate: float, period: float) -> None:
        self.torque_limit = np.asarray(torque_limit, dtype=float).copy()
        if self.torque_limit.ndim != 1 or not np.all(self.torque_limit > 0.0):
            raise InvalidArgument(
                "torque_limit", "positive per-joint limits (nv,) [N m]", self.torque_limit
            )
        self.step = positive_scalar("rate", rate) * positive_scalar("period", period)
        self.previous = np.zeros(self.torque_limit.size)
        self._low = np.zeros(self.torque_limit.size)
        self._high = np.zeros(self.torque_limit.size)

    def reset(self, previous: FloatArray) -> None:
        """Start from the command the robot applies now (nv,) [N m] (saturated)."""
        np.clip(vector("previous", previous, self.previous.size), -self.torque_limit,
                self.torque_limit, out=self.previous)  # fmt: skip

    def apply(self, torque: FloatArray, out: FloatArray) -> FloatArray:
        """The limited command of ``torque`` (nv,) [N m], written into ``out`` (nv,)."""
        np.clip(torque, -self.torque_limit, self.torque_limit, out=out)
        np.subtract(self.previous, self.step, out=self._low)
        np.add(self.previous, self.step, out=self._high)
        np.clip(out, self._low, self._high, out=out)
        np.clip(out, -self.torque_limit, self.torque_limit, out=out)  # (a start beyond them)
        self.previous[:] = out
        return out


@dataclass(frozen=True)
class Guards:
    """Limits that stop a live run.

    Attributes:
        max_joint_velocity: Largest joint speed allowed [rad/s] (scalar or (nv,)).
        workspace: ``(low, high)`` corners of the box the tip must stay in [m] (3,) each,
            or ``None`` (no box).
    """

    max_joint_velocity: float | FloatArray = 1.0
    workspace: tuple[FloatArray, FloatArray] | None = None

    def check(self, dq: FloatArray, tip: FloatArray, time: float, box: bool = True) -> None:
        """Raise :class:`~adaptive_interaction.errors.SafetyStop` if a guard is crossed at
        the robot time ``time`` [s] by the joint velocity ``dq`` (nv,) or (``box``) the tip
        ``tip`` (3,)."""
        if np.any(np.abs(dq) > self.max_joint_velocity):
            joint = int(np.argmax(np.abs(dq) - self.max_joint_velocity))
            raise SafetyStop(
                f"at t = {time:.3f} s joint {joint + 1} moves at {dq[joint]:.3g} rad/s, over the "
                f"guard's {np.broadcast_to(self.max_joint_velocity, dq.shape)[joint]:.3g} rad/s"
            )
        if box and self.workspace is not None:
            low, high = self.workspace
            if np.any(tip < low) or np.any(tip > high):
                raise SafetyStop(
                    f"at t = {time:.3f} s the tip at {np.round(tip, 4).tolist()} m left the "
                    f"workspace box {np.round(low, 4).tolist()}..{np.round(high, 4).tolist()} m"
                )

    @classmethod
    def around(cls, points: FloatArray, margin: float, max_joint_velocity: float) -> Guards:
        """Guards with the box of ``points`` (n, 3) [m] grown by ``margin`` [m]."""
        points = np.atleast_2d(np.asarray(points, dtype=float))
        vector("points[0]", points[0], 3)
        margin = positive_scalar("margin", margin)
        box = (points.min(axis=0) - margin, points.max(axis=0) + margin)
        return cls(positive_scalar("max_joint_velocity", max_joint_velocity), box)


def default_guards(schedule: PhaseSchedule, scenario: Scenario, tracker: Tracker) -> Guards:
    """The box 0.15 m around every point the tip is to pass (the path; the free motion and
    the approach after it), and a joint speed of 1 rad/s or 1.25 times the free stage's
    fastest, whichever is more."""
    times = np.linspace(0.0, scenario.duration, 200)
    points = [scenario.task.path.sample(t)[0] for t in times]
    speed = GUARD_JOINT_SPEED
    stage = schedule.free
    if stage is not None:
        approach = 2.0 * stage.approach.move_duration
        samples = [stage.free.sample(t) for t in np.linspace(0.0, stage.free.duration, 400)]
        samples += [stage.approach.sample(t) for t in np.linspace(0.0, approach, 200)]
        points += [tracker.tip_position(q) for q, _, _ in samples]
        speed = max(speed, 1.25 * max(float(np.abs(dq).max()) for _, dq, _ in samples))
    return Guards.around(np.array(points), GUARD_MARGIN, speed)
