"""The :class:`Tracker` protocol: a Cartesian tip reference turned into a joint reference.

Both inverse kinematics implement it: :class:`~.ik.InverseKinematics` (exact position IK,
square tasks such as the paper's planar arm) and :class:`~.clik.ClosedLoopIK` (closed-loop
IK holding a tool orientation, any spatial arm). A simulation, or a user's loop, calls
``reset`` once at the start of a task and ``track`` every control period.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from .._validation import FloatArray


@runtime_checkable
class Tracker(Protocol):
    """Turns the tip reference ``(x_d, ẋ_d, ẍ_d)`` into ``(q_d, q̇_d, q̈_d)``."""

    def reset(self, q: FloatArray) -> None:
        """Start at the joint reference ``q`` (nq,), at rest."""
        ...

    def track(
        self,
        position: FloatArray,
        velocity: FloatArray,
        acceleration: FloatArray,
        dt: float,
        time: float = 0.0,
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The joint reference for the tip at ``position`` [m], ``velocity`` [m/s] and
        ``acceleration`` [m/s²] (world, each (3,)) this period of ``dt`` [s]; ``time`` [s]
        names the moment in errors."""
        ...

    def solve(self, q_guess: FloatArray, position: FloatArray, time: float = 0.0) -> FloatArray:
        """A configuration (nq,) whose tip reaches ``position``, from ``q_guess``."""
        ...

    def tip_position(self, q: FloatArray) -> FloatArray:
        """The tip position (3,) [m] at ``q``."""
        ...
