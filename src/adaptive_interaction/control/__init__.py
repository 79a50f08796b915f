"""The controller: law (7) with the estimation laws (8), (14)–(15), and the outer loop (19).

Parts:
    phase: :class:`Phase`, which estimation law runs.
    gains: :class:`Gains` (Table 3), :func:`adaptation_gain`.
    gain_schedule: the gains as they change (a blend), each period checked against them.
    step_period: the period and gains a step runs with, and the maps rebuilt from them.
    mixing: the one product that builds every error vector of a step.
    step_buffers: everything a step reads and writes (``σ``, ``Y_aᵀ``, ``π̂_a``, ``τ``).
    laws: the parameter laws of (8), Euclidean and log-Cholesky.
    phase_laws: the law of each phase (8, identify, 15, fixed) and its torque (7).
    limits: the safeguards as limits (box, balls, dead zone, leakage, torque).
    safeguards: :class:`Safeguards` (settings) and the limits built from them.
    frozen_dynamics: ``Y π̂`` by RNEA when ``π̂`` is frozen (eq. 14).
    controller: :class:`AdaptiveInteractionController`, the step that wires them.
    force_loop: :class:`ForceLoop`, eq. (19).
    contact_detection: :class:`ContactDetection`, :class:`ContactDetector`.
    normal_estimate: :class:`NormalEstimation`, :class:`NormalEstimator` (``n̂`` from ``ĥ``).
    drive_compensation: :class:`DriveCompensation`, the command for drives of known gains.
"""

from .contact_detection import ContactDetection, ContactDetector
from .controller import PARAMETRIZATIONS, AdaptiveInteractionController
from .drive_compensation import DriveCompensation
from .force_loop import ForceLoop
from .gains import Gains, adaptation_gain
from .normal_estimate import NormalEstimation, NormalEstimator
from .phase import Phase
from .safeguards import Safeguards

__all__ = [
    "PARAMETRIZATIONS",
    "AdaptiveInteractionController",
    "ContactDetection",
    "ContactDetector",
    "DriveCompensation",
    "ForceLoop",
    "Gains",
    "NormalEstimation",
    "NormalEstimator",
    "Phase",
    "Safeguards",
    "adaptation_gain",
]
