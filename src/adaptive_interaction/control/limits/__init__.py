"""The safeguards of the estimation laws as limits, each its own object (:class:`Limit`).

Parts:
    limit: :class:`Limit` (the interface) and :class:`Limits` (the composed list).
    dead_zone: :class:`DeadZone`, no adaptation within the noise.
    leakage: :class:`Leakage`, σ-modification toward the initial estimate.
    parameter_box: :class:`ParameterBox`, ``π̂`` within bounds.
    wrench_ball: :class:`WrenchBall`, ``‖ĥ_f‖`` or ``‖ĥ_m‖`` within a bound.
    torque_limit: :class:`TorqueLimit`, the torque clipped, adaptation paused.
"""

from .dead_zone import DeadZone
from .leakage import Leakage
from .limit import Limit, Limits
from .parameter_box import ParameterBox
from .torque_limit import TorqueLimit
from .wrench_ball import WrenchBall

__all__ = ["DeadZone", "Leakage", "Limit", "Limits", "ParameterBox", "TorqueLimit", "WrenchBall"]
