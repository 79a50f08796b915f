"""What a live loop needs of a robot: read the state with its time stamp, write a torque.

A :class:`Connection` is the one seam between the controller and a robot's torque interface.
:class:`~.franka.FrankaConnection` implements it over libfranka; another robot (a UR over
RTDE, a ros2_control hardware interface) is one more file implementing the same five calls.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from .._validation import FloatArray


@dataclass(eq=False)
class RobotState:
    """One cycle's measurement, in buffers the connection reuses (no allocation per cycle).

    Attributes:
        time: The robot's own clock [s] (not the wall clock: a gap of more than one period
            is a missed cycle).
        q: Joint positions [rad] (nq,).
        dq: Joint velocities [rad/s] (nv,).
        gravity: The torque the robot adds to every command by itself [N m] (nv,): a Franka
            compensates gravity with its own model; zero for a robot that does not.
        commanded: The last command the robot reports receiving [N m] (nv,), without the
            gravity it adds (libfranka's ``tau_J_d``: the command lag shows in it, and the
            rate limit starts from it).
    """

    nv: int
    time: float = 0.0
    q: FloatArray = field(init=False)
    dq: FloatArray = field(init=False)
    gravity: FloatArray = field(init=False)
    commanded: FloatArray = field(init=False)

    def __post_init__(self) -> None:
        self.q, self.dq = np.zeros(self.nv), np.zeros(self.nv)
        self.gravity, self.commanded = np.zeros(self.nv), np.zeros(self.nv)


class Connection(Protocol):
    """A robot's torque interface, one cycle at a time.

    ``start`` enters torque control and returns the first state; then each cycle ``read``
    blocks until the next state and ``write`` sends a joint torque; ``finish`` ends the
    motion (the robot holds itself, as after a completed motion); ``close`` releases it.
    ``finish`` and ``close`` are safe to call after a failure and more than once.
    """

    #: The robot's control period [s] (the one its rate limits are stated per).
    period: float
    #: The robot's joint torque limits [N m] (nv,).
    torque_limit: FloatArray

    def start(self) -> RobotState: ...

    def read(self) -> RobotState: ...

    def write(self, torque: FloatArray) -> None: ...

    def finish(self) -> None: ...

    def close(self) -> None: ...
