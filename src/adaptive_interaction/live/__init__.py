"""Live runs on a robot's torque interface (``pip install ".[franka]"`` for a Franka).

* connection: :class:`Connection` (the seam a robot implements), :class:`RobotState`.
* franka: :class:`FrankaConnection` (libfranka), franka_sim: :class:`SimulatedFranka`
  (franky-sim, the libfranka protocol over MuJoCo, in a child process).
* limits: :class:`CommandLimits` (saturation, torque rate), :class:`Guards`.
* loop: :class:`LiveLoop`, :func:`run_live`; timing: :class:`TimingReport`.
* fr3: the Franka's model and table task.
"""

from .connection import Connection, RobotState
from .fr3 import EndEffector, check_against_libfranka, franka_robot, franka_task
from .franka import FrankaConnection
from .franka_sim import SimulatedFranka
from .limits import FRANKA_TORQUE_RATE, CommandLimits, Guards
from .loop import LiveLoop, LiveResult, run_live
from .timing import TimingReport

__all__ = [
    "FRANKA_TORQUE_RATE",
    "CommandLimits",
    "Connection",
    "EndEffector",
    "FrankaConnection",
    "Guards",
    "LiveLoop",
    "LiveResult",
    "RobotState",
    "SimulatedFranka",
    "TimingReport",
    "check_against_libfranka",
    "franka_robot",
    "franka_task",
    "run_live",
]
