"""Reference paths: the Cartesian contact path and rest-to-rest joint moves.

The controller tracks a joint reference ``(q_d, q̇_d, q̈_d)``. In contact tasks it comes from
a Cartesian tip reference ``x_d(t) = path(t) + δx_n(t) n`` (the force loop's shift, eq. 19,
along the normal) through inverse kinematics (:mod:`.ik`, :mod:`.clik`); in free motion
from joint trajectories (this module, :mod:`.exciting`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import FloatArray, positive_scalar, vector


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
    _delta: FloatArray = field(init=False, repr=False, compare=False)
    _floats: tuple[list[float], list[float]] = field(init=False, repr=False, compare=False)

    def __init__(
        self, start: ArrayLike, end: ArrayLike, duration: float, delay: float = 0.0
    ) -> None:
        object.__setattr__(self, "start", vector("start", start, 3).copy())
        object.__setattr__(self, "end", vector("end", end, 3).copy())
        object.__setattr__(self, "duration", positive_scalar("duration", duration))
        object.__setattr__(self, "delay", positive_scalar("delay", delay, allow_zero=True))
        object.__setattr__(self, "_delta", self.end - self.start)
        # Python floats of start and delta, for sample_shifted (NumPy costs ~0.4 µs a call).
        object.__setattr__(self, "_floats", (self.start.tolist(), self._delta.tolist()))

    def sample(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Position [m], velocity [m/s] and acceleration [m/s²] at time ``t`` [s], each (3,)."""
        s, ds, dds = quintic_timing((t - self.delay) / self.duration)
        delta = self._delta
        return (
            self.start + s * delta,
            (ds / self.duration) * delta,
            (dds / self.duration**2) * delta,
        )

    def sample_shifted(
        self, t: float, normal: FloatArray, shift: tuple[float, float, float]
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """:meth:`sample` moved along ``normal`` (3,) by the force loop's shift (eq. 19):
        ``shift = (δx_n, δẋ_n, δẍ_n)`` [m, m/s, m/s²] is added to the position, velocity
        and acceleration. The same operations as ``sample(t)[i] + shift[i] * normal`` in
        Python floats (the same numbers; nine NumPy calls cost ~4 µs)."""
        if not (isinstance(normal, np.ndarray) and normal.shape == (3,)):
            normal = vector("normal", normal, 3)
        s, ds, dds = quintic_timing((t - self.delay) / self.duration)
        v, a = ds / self.duration, dds / self.duration**2
        ((x0, x1, x2), (d0, d1, d2)), (n0, n1, n2) = self._floats, normal.tolist()
        e, de, dde = shift
        return (
            np.array([x0 + s * d0 + e * n0, x1 + s * d1 + e * n1, x2 + s * d2 + e * n2]),
            np.array([v * d0 + de * n0, v * d1 + de * n1, v * d2 + de * n2]),
            np.array([a * d0 + dde * n0, a * d1 + dde * n1, a * d2 + dde * n2]),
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
