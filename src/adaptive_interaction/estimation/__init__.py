"""Estimators beside the controller.

Parts:
    observer: :class:`MomentumObserver`, a generalized-momentum wrench observer (baseline).
    excitation: :class:`ExcitationMonitor` and :class:`Excitation`, eqs. (12) and (18).
    stiction: :func:`stiction_bound`, what joint stiction hides from a wrench estimate.
    offline_fit: :func:`offline_fit`, weighted least squares on recorded free motion, then a
        physically consistent π̂ (log-Cholesky coordinates).
"""

from .excitation import Excitation, ExcitationMonitor
from .observer import MAX_GAIN_STEP, MomentumObserver
from .offline_fit import OfflineFit, joint_accelerations, offline_fit
from .stiction import stiction_bound

__all__ = [
    "MAX_GAIN_STEP",
    "Excitation",
    "ExcitationMonitor",
    "MomentumObserver",
    "OfflineFit",
    "joint_accelerations",
    "offline_fit",
    "stiction_bound",
]
