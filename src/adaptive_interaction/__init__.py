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
    ContactDetection,
    ContactDetector,
    ForceLoop,
    Gains,
    Phase,
    Safeguards,
    adaptation_gain,
)
from .dynamics import (
    BaseParameters,
    LogCholeskyMap,
    NonPhysicalParameters,
    Regressor,
    physical_margin,
    physical_violations,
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
    PlantMismatch,
    RobotNotFound,
    ScenarioNotFound,
    SimulationDiverged,
    UnreachableTarget,
)
from .estimation import Excitation, ExcitationMonitor, MomentumObserver, stiction_bound
from .reference import ClosedLoopIK, ExcitingTrajectory, InverseKinematics, LinearPath, Tracker
from .robot import WRENCH_COMPONENTS, Robot, load_robot, robot_names
from .simulation import (
    INTEGRATORS,
    PLANTS,
    ContactPlane,
    ContactTask,
    Estimation,
    Faults,
    Identification,
    Log,
    PayloadChange,
    Physics,
    PinocchioPlant,
    Plant,
    Scenario,
    Sensing,
    SurfaceStep,
    simulate,
)

__version__ = "0.1.0"

__all__ = [
    "INTEGRATORS",
    "PARAMETRIZATIONS",
    "PLANTS",
    "WRENCH_COMPONENTS",
    "AdaptiveInteractionController",
    "AdaptiveInteractionError",
    "BaseParameters",
    "ClosedLoopIK",
    "ContactDetection",
    "ContactDetector",
    "ContactPlane",
    "ContactTask",
    "Estimation",
    "Excitation",
    "ExcitationMonitor",
    "ExcitingTrajectory",
    "Faults",
    "ForceLoop",
    "FrameNotFound",
    "Gains",
    "Identification",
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
    "Physics",
    "PinocchioPlant",
    "Plant",
    "PlantMismatch",
    "Regressor",
    "Robot",
    "RobotNotFound",
    "Safeguards",
    "Scenario",
    "ScenarioNotFound",
    "Sensing",
    "SimulationDiverged",
    "SurfaceStep",
    "SweepResult",
    "Tracker",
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
    "stiction_bound",
    "sweep",
]
