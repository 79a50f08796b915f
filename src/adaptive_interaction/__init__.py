"""adaptive-interaction: sensorless force/position control of robot arms on Pinocchio.

A Slotine–Li adaptive controller whose parameter vector is augmented with the contact
wrench, so the wrench is estimated without a force sensor, plus an outer loop that
regulates the estimated normal force ("Adaptive interaction robot control with estimation
of contact force", eqs. 1–19).
"""

from . import scenarios
from .analysis.sweep import SweepResult, Variant, sweep
from .control import (
    PARAMETRIZATIONS,
    AdaptiveInteractionController,
    Gains,
    Phase,
    adaptation_gain,
)
from .control.contact_detection import ContactDetection, ContactDetector
from .control.force_loop import ForceLoop
from .control.safeguards import Safeguards
from .dynamics.base_parameters import BaseParameters
from .dynamics.physical import (
    LogCholeskyMap,
    NonPhysicalParameters,
    physical_margin,
    physical_violations,
)
from .dynamics.regressor import Regressor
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
from .estimation.excitation import Excitation, ExcitationMonitor
from .estimation.observer import MomentumObserver
from .reference.paths import ExcitingTrajectory, InverseKinematics, LinearPath
from .robot import WRENCH_COMPONENTS, Robot, load_robot, robot_names
from .simulation.faults import Faults, PayloadChange, SurfaceStep
from .simulation.run import Log, Plant, Scenario, simulate
from .simulation.surfaces import ContactPlane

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
