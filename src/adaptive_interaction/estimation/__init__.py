"""Estimators beside the controller.

Parts:
    observer: :class:`MomentumObserver`, a generalized-momentum wrench observer (baseline).
    excitation: :class:`ExcitationMonitor` and :class:`Excitation`, eqs. (12) and (18).
"""

from .excitation import Excitation, ExcitationMonitor
from .observer import MAX_GAIN_STEP, MomentumObserver

__all__ = ["MAX_GAIN_STEP", "Excitation", "ExcitationMonitor", "MomentumObserver"]
