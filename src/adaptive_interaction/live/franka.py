"""A Franka (FR3, Panda) through libfranka's torque interface (``pip install ".[franka]"``).

The robot's conventions, made explicit:

* the FCI adds gravity to every torque command with the robot's own model, so the command
  is the controller's torque minus that gravity (:attr:`RobotState.gravity`, read from
  libfranka's model each cycle); the controller's regressor still adapts its gravity terms;
* libfranka's model gives gravity only for the acceleration ``O_ddP_O`` the state carries;
  a robot fills it, a simulator may send zeros: then Earth's is assumed, base upright;
* the robot's time stamps, not the wall clock, time the loop.

``Robot(host, RealtimeConfig.kIgnore)`` is used where the kernel is not real-time (say so in
the run's report; on the bench use a real-time kernel and ``realtime=True``).
"""

from __future__ import annotations

import contextlib
import os
import socket
from typing import Any

import numpy as np

from .._validation import FloatArray
from ..errors import InvalidArgument, RobotUnreachable
from .connection import RobotState

#: libfranka's command port; the host is probed there first, so a host that does not answer
#: is refused within ``timeout`` (libfranka itself may wait much longer).
FCI_PORT = 1337
#: The FR3's and Panda's joint torque limits [N m] (libfranka ``kMaxTorque``... per joint).
FRANKA_TORQUE_LIMIT = np.array([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0])
#: Gravity assumed where the state carries none [m/s²] (the base upright).
EARTH_GRAVITY = (0.0, 0.0, -9.81)


def _pylibfranka() -> Any:
    """pylibfranka, or a clear error naming the extra that brings it."""
    try:
        import pylibfranka
    except ModuleNotFoundError as error:
        if error.name != "pylibfranka":
            raise
        raise InvalidArgument(
            "robot",
            'pylibfranka for a Franka: pip install ".[franka]" (or pip install pylibfranka)',
            "pylibfranka (not installed)",
        ) from error
    return pylibfranka


def probe(host: str, port: int = FCI_PORT, timeout: float = 3.0) -> None:
    """Raise :class:`~adaptive_interaction.errors.RobotUnreachable` unless ``host`` accepts
    a TCP connection on ``port`` within ``timeout`` [s]."""
    try:
        with socket.create_connection((host, port), timeout=timeout):
            pass
    except TimeoutError as error:
        raise RobotUnreachable(host, f"no answer on port {port} within {timeout:g} s") from error
    except OSError as error:
        raise RobotUnreachable(host, f"port {port}: {error.strerror or error}") from error


class FrankaConnection:
    """A Franka's torque control over libfranka (:class:`~.connection.Connection`).

    Args:
        host: The robot's (or its simulator's) address.
        timeout: How long to wait for the host to answer [s].
        realtime: Require a real-time kernel (libfranka's ``RealtimeConfig.kEnforce``).

    Raises:
        RobotUnreachable: The host does not answer or refuses libfranka's connection.
        InvalidArgument: pylibfranka is not installed.
    """

    period = 1e-3
    torque_limit = FRANKA_TORQUE_LIMIT

    def __init__(self, host: str, timeout: float = 3.0, realtime: bool = False) -> None:
        franka = _pylibfranka()
        self.host = host
        probe(host, timeout=timeout)
        config = franka.RealtimeConfig.kEnforce if realtime else franka.RealtimeConfig.kIgnore
        # libfranka raises the calling thread to SCHED_FIFO 99 where it may (as root), even
        # with kIgnore; every process started after inherits it, and a BLAS pool spinning
        # at that priority on a small machine never lets its own threads run. Without
        # ``realtime`` the policy is given back at once; with it, at close.
        self._scheduler = (os.sched_getscheduler(0), os.sched_getparam(0))
        self._realtime = realtime
        try:
            self.robot = franka.Robot(host, config)
            self._restore_scheduler(realtime)
            self.model = self.robot.load_model()
        except (franka.NetworkException, franka.FrankaException, RuntimeError) as error:
            raise RobotUnreachable(host, str(error)) from error
        self._franka = franka
        self._control = None
        self._state = RobotState(7)
        self._last = None
        self._finished = False

    def read_state(self) -> object:
        """The robot's full libfranka state, outside a control loop."""
        return self._with_gravity(self.robot.read_once())

    @property
    def raw_state(self) -> Any:
        """libfranka's full state of the last :meth:`read` (its model's argument)."""
        return self._last

    def start(self) -> RobotState:
        """Enter torque control; the first state."""
        self._control = self.robot.start_torque_control()
        self._restore_scheduler(self._realtime)
        self._finished = False
        return self.read()

    def read(self) -> RobotState:
        """Block for the next state (the buffers of :attr:`state`, refilled)."""
        assert self._control is not None, "start() first"
        raw, _ = self._control.readOnce()
        self._last = self._with_gravity(raw)
        state = self._state
        state.time = raw.time.to_sec()
        state.q[:] = raw.q
        state.dq[:] = raw.dq
        state.gravity[:] = self.model.gravity(raw)
        state.commanded[:] = raw.tau_J_d
        return state

    def write(self, torque: FloatArray) -> None:
        """Send a joint torque (7,) [N m] (the robot adds its gravity to it)."""
        assert self._control is not None, "start() first"
        self._control.writeOnce(self._franka.Torques(torque.tolist()))

    def finish(self) -> None:
        """End the motion: a zero command marked ``motion_finished``."""
        if self._control is None or self._finished:
            return
        self._finished = True
        command = self._franka.Torques([0.0] * 7)
        command.motion_finished = True
        self._control.writeOnce(command)

    def close(self) -> None:
        """Release the control and the connection; the thread's scheduling as it was."""
        self._restore_scheduler(False)
        self._control = None
        robot, self.robot = getattr(self, "robot", None), None
        if robot is not None:
            with contextlib.suppress(Exception):  # after a fault there is nothing left to stop
                robot.stop()

    def _restore_scheduler(self, keep: bool) -> None:
        """The thread's scheduling policy as before the connection (unless ``keep``)."""
        if keep:
            return
        policy, parameters = self._scheduler
        with contextlib.suppress(OSError):
            os.sched_setscheduler(0, policy, parameters)

    def libfranka_model(self, state: object) -> tuple[FloatArray, FloatArray, FloatArray]:
        """libfranka's mass matrix (7, 7), gravity (7,) and zero Jacobian (6, 7) at a state
        (column-major arrays turned into NumPy's order)."""
        mass = np.array(self.model.mass(state)).reshape(7, 7, order="F")
        gravity = np.array(self.model.gravity(state))
        jacobian = np.array(self.model.zero_jacobian(state))
        return mass, gravity, jacobian.reshape(6, 7, order="F")

    def _with_gravity(self, raw: Any) -> Any:
        """The state with Earth's gravity where it carries none (see the module docstring)."""
        if not any(raw.O_ddP_O):
            raw.O_ddP_O = EARTH_GRAVITY
        return raw
