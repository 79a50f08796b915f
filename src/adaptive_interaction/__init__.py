"""adaptive-interaction: sensorless force/position control of robot arms on Pinocchio.

A Slotine–Li adaptive controller whose parameter vector is augmented with the contact
wrench, so the wrench is estimated without a force sensor, plus an outer loop that
regulates the estimated normal force ("Adaptive interaction robot control with estimation
of contact force", eqs. 1–19).

The top level holds what a control loop of one's own needs: a robot, its regressor, the
controller with its gains, safeguards and force loop, the simulation with its log and the
registered scenarios, and the errors a caller catches. The rest lives in its subpackage:
:mod:`.control`, :mod:`.dynamics`, :mod:`.estimation`, :mod:`.reference`,
:mod:`.simulation`, :mod:`.analysis`, :mod:`.live`, and every error and warning in
:mod:`.errors`.
"""

from __future__ import annotations

import importlib

from . import errors, scenarios
from .analysis.sweep import sweep
from .control import AdaptiveInteractionController, ForceLoop, Gains, Phase, Safeguards
from .dynamics import Regressor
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
)
from .robot import Robot, load_robot, robot_names
from .simulation import Log, Scenario, simulate

__version__ = "0.1.0"

__all__ = [
    "AdaptiveInteractionController",
    "AdaptiveInteractionError",
    "ForceLoop",
    "FrameNotFound",
    "Gains",
    "InvalidArgument",
    "Log",
    "ModelError",
    "NonFiniteTorque",
    "NonFiniteValue",
    "NotObservable",
    "Phase",
    "Regressor",
    "Robot",
    "RobotNotFound",
    "Safeguards",
    "Scenario",
    "ScenarioNotFound",
    "SimulationDiverged",
    "__version__",
    "errors",
    "load_robot",
    "robot_names",
    "scenarios",
    "simulate",
    "sweep",
]

#: The subpackages a name outside the top level is looked up in, to say where it is.
SUBPACKAGES = (
    "control",
    "dynamics",
    "estimation",
    "reference",
    "simulation",
    "analysis",
    "live",
    "errors",
    "robot",
)


def __getattr__(name: str) -> object:
    """A subpackage not imported by the top level (:mod:`.live`), imported on first use;
    else a name that is not at the top level: an ``AttributeError`` that says where it is."""
    if name in SUBPACKAGES:
        return importlib.import_module(f"{__name__}.{name}")
    if not name.startswith("_"):
        for package in SUBPACKAGES:
            module = importlib.import_module(f"{__name__}.{package}")
            exported = getattr(module, "__all__", None)
            if (
                name in exported
                if exported is not None
                else isinstance(vars(module).get(name), type)
            ):
                raise AttributeError(
                    f"module {__name__!r} has no attribute {name!r}: "
                    f"it is {__name__}.{package}.{name}"
                )
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
