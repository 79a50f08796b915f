"""adaptive-interaction: sensorless force/position control of robot arms on Pinocchio.

A Slotine–Li adaptive controller whose parameter vector is augmented with the contact
wrench, so the wrench is estimated without a force sensor, plus an outer loop that
regulates the estimated normal force ("Adaptive interaction robot control with estimation
of contact force", eqs. 1–19).
"""

from . import scenarios
from .base_parameters import BaseParameters
from .contact import ContactPlane
from .contact_detection import ContactDetection, ContactDetector
from .controller import (
    PARAMETRIZATIONS,
    AdaptiveInteractionController,
    Gains,
    Phase,
    adaptation_gain,
)
from .errors import (
    AdaptiveInteractionError,
    FrameNotFound,
    InsufficientExcitation,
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
from .excitation import Excitation, ExcitationMonitor
from .faults import Faults, PayloadChange, SurfaceStep
from .force_loop import ForceLoop
from .observer import MomentumObserver
from .physical import LogCholeskyMap, NonPhysicalParameters, physical_margin, physical_violations
from .reference import ExcitingTrajectory, InverseKinematics, LinearPath
from .regressor import Regressor
from .robot import WRENCH_COMPONENTS, Robot, load_robot, robot_names
from .safeguards import Safeguards
from .simulation import Log, Plant, Scenario, simulate
from .sweep import SweepResult, Variant, sweep

__version__ = "0.1.0"

__all__ = [
    "PARAMETRIZATIONS",
    "WRENCH_COMPONENTS",
    "AdaptiveInteractionController",
    "AdaptiveInteractionError",
    "BaseParameters",
    "ContactDetection",
    "ContactDetector",
    "ContactPlane",
    "Excitation",
    "ExcitationMonitor",
    "ExcitingTrajectory",
    "Faults",
    "ForceLoop",
    "FrameNotFound",
    "Gains",
    "InsufficientExcitation",
    "InvalidArgument",
    "InverseKinematics",
    "LinearPath",
    "Log",
    "LogCholeskyMap",
    "ModelError",
    "MomentumObserver",
    "NonFiniteTorque",
    "NonFiniteValue",
    "NonPhysicalParameters",
    "NotObservable",
    "PayloadChange",
    "Phase",
    "Plant",
    "Regressor",
    "Robot",
    "RobotNotFound",
    "Safeguards",
    "Scenario",
    "ScenarioNotFound",
    "SimulationDiverged",
    "SurfaceStep",
    "SweepResult",
    "UnreachableTarget",
    "Variant",
    "__version__",
    "adaptation_gain",
    "load_robot",
    "physical_margin",
    "physical_violations",
    "robot_names",
    "scenarios",
    "simulate",
    "sweep",
]
