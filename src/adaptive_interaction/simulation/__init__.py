"""Closed-loop simulation: the plant, the surfaces, sensing and faults, the scenario, the log.

Parts:
    run: the Pinocchio plant, :class:`Scenario`, :class:`Log` and :func:`simulate`.
    surfaces: :class:`ContactPlane`, the environment of eqs. (5)–(6).
    faults: :class:`Faults` injected into a run.
"""

from .faults import Faults, PayloadChange, SurfaceStep
from .run import Log, Plant, Scenario, build_controller, simulate
from .surfaces import ContactPlane

__all__ = [
    "ContactPlane",
    "Faults",
    "Log",
    "PayloadChange",
    "Plant",
    "Scenario",
    "SurfaceStep",
    "build_controller",
    "simulate",
]
