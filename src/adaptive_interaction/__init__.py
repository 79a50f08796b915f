"""adaptive-interaction: sensorless force/position control of robot arms on Pinocchio.

A Slotine–Li adaptive controller whose parameter vector is augmented with the contact
wrench, so the wrench is estimated without a force sensor, plus an outer loop that
regulates the estimated normal force ("Adaptive interaction robot control with estimation
of contact force", eqs. 1–19).
"""

from . import scenarios
from .contact import ContactPlane
from .controller import AdaptiveInteractionController, Gains, Phase, adaptation_gain
from .errors import (
    AdaptiveInteractionError,
    FrameNotFound,
    InvalidArgument,
    ModelError,
    NonFiniteTorque,
    NonFiniteValue,
    NotObservable,
    RobotNotFound,
    ScenarioNotFound,
    SimulationDiverged,
    UnreachableTarget,
)
from .force_loop import ForceLoop
from .reference import ExcitingTrajectory, InverseKinematics, LinearPath
from .regressor import Regressor
from .robot import WRENCH_COMPONENTS, Robot, load_robot, robot_names
from .simulation import Log, Plant, Scenario, simulate

__version__ = "0.1.0"

__all__ = [
    "WRENCH_COMPONENTS",
    "AdaptiveInteractionController",
    "AdaptiveInteractionError",
    "ContactPlane",
    "ExcitingTrajectory",
    "ForceLoop",
    "FrameNotFound",
    "Gains",
    "InvalidArgument",
    "InverseKinematics",
    "LinearPath",
    "Log",
    "ModelError",
    "NonFiniteTorque",
    "NonFiniteValue",
    "NotObservable",
    "Phase",
    "Plant",
    "Regressor",
    "Robot",
    "RobotNotFound",
    "Scenario",
    "ScenarioNotFound",
    "SimulationDiverged",
    "UnreachableTarget",
    "__version__",
    "adaptation_gain",
    "load_robot",
    "robot_names",
    "scenarios",
    "simulate",
]
