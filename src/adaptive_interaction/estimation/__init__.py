"""Estimators beside the controller.

Parts:
    observer: :class:`MomentumObserver`, a generalized-momentum wrench observer (baseline).
    momentum: the momentum ``B q̇`` and the model's part of its rate, which it integrates.
    excitation: :class:`ExcitationMonitor` and :class:`Excitation`, eqs. (12) and (18).
    stiction: :func:`stiction_bound`, what joint stiction hides from a wrench estimate.
    offline_fit: :func:`offline_fit`, weighted least squares on recorded free motion, then a
        physically consistent π̂ (log-Cholesky coordinates).
    conditioning: :func:`identification_samples`, a recorded motion zero-phase filtered
        for the fit (no differentiated noise), at :func:`identification_cutoff`.
    identification: :func:`guarded_identification`, the fit that replaces π̂ only if it
        predicts held-out torque better, with its covariance.
    model_bound: :func:`model_bounds`, what the model's uncertainty hides from ĥ.
"""

from .conditioning import IdentificationSamples, identification_cutoff, identification_samples
from .excitation import Excitation, ExcitationMonitor
from .identification import Identification, aligned_samples, guarded_identification
from .model_bound import model_bounds, prior_base_covariance
from .observer import MAX_GAIN_STEP, MomentumObserver
from .offline_fit import OfflineFit, joint_accelerations, offline_fit
from .stiction import stiction_bound

__all__ = [
    "MAX_GAIN_STEP",
    "Excitation",
    "ExcitationMonitor",
    "Identification",
    "IdentificationSamples",
    "MomentumObserver",
    "OfflineFit",
    "aligned_samples",
    "guarded_identification",
    "identification_cutoff",
    "identification_samples",
    "joint_accelerations",
    "model_bounds",
    "offline_fit",
    "prior_base_covariance",
    "stiction_bound",
]
