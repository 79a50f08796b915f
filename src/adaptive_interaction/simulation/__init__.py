"""Closed-loop simulation: the plant, the surfaces, sensing and faults, the scenario, the log.

Parts:
    plant: the :class:`Plant` protocol and :class:`PinocchioPlant`, the built-in plant.
    integrators: its Runge–Kutta 4 and semi-implicit Euler steps.
    friction_stiffness: how stiff the joint friction is for RK4, and what integrates it.
    surfaces: the :class:`Surface` protocol and :class:`ContactPlane`, the environment of
        eqs. (5)–(6).
    curved_surfaces: :class:`ContactSphere`, :class:`ContactCylinder` (a local normal).
    sensing: :class:`Sensor`, quantised and noisy measurement.
    faults: :class:`Faults` (settings) and :class:`Disturbances` (their action on a run).
    scenario: :class:`Scenario`, one experiment.
    scenario_parts: its named parts, :class:`ContactTask`, :class:`Identification`,
        :class:`Estimation`, :class:`Sensing`, :class:`Physics`.
    log: :class:`Log` (one schema) and its :class:`Recorder`.
    schedule: :class:`PhaseSchedule`, identify → approach → contact task.
    monitors: the observer and the excitation monitor beside the controller.
    run: :func:`simulate` and the builders of its parts.
"""

from .build import build_controller, build_plant, build_tracker, task_start_configuration
from .curved_surfaces import ContactCylinder, ContactSphere
from .drives import DriveError
from .faults import Disturbances, Faults, PayloadChange, SurfaceStep
from .friction_stiffness import friction_rate
from .log import Log, Recorder
from .plant import INTEGRATORS, PinocchioPlant, Plant
from .run import simulate
from .scenario import Scenario
from .scenario_parts import PLANTS, ContactTask, Estimation, Identification, Physics, Sensing
from .schedule import PhaseSchedule, StepCommand
from .sensing import Sensor
from .surfaces import ContactPlane, Surface

__all__ = [
    "INTEGRATORS",
    "PLANTS",
    "ContactCylinder",
    "ContactPlane",
    "ContactSphere",
    "ContactTask",
    "Disturbances",
    "DriveError",
    "Estimation",
    "Faults",
    "Identification",
    "Log",
    "PayloadChange",
    "PhaseSchedule",
    "Physics",
    "PinocchioPlant",
    "Plant",
    "Recorder",
    "Scenario",
    "Sensing",
    "Sensor",
    "StepCommand",
    "Surface",
    "SurfaceStep",
    "build_controller",
    "build_plant",
    "build_tracker",
    "friction_rate",
    "simulate",
    "task_start_configuration",
]
