"""Estimators beside the controller.

Parts:
    observer: :class:`MomentumObserver`, a generalized-momentum wrench observer (baseline).
    excitation: :class:`ExcitationMonitor` and :class:`Excitation`, eqs. (12) and (18).
    stiction: :func:`stiction_bound`, what joint stiction hides from a wrench estimate.
"""

from .excitation import Excitation, ExcitationMonitor
from .observer import MAX_GAIN_STEP, MomentumObserver
from .stiction import stiction_bound

__all__ = [
    "MAX_GAIN_STEP",
    "Excitation",
    "ExcitationMonitor",
    "MomentumObserver",
    "stiction_bound",
]
