"""The dead zone: no adaptation while the tracking error is within the noise."""

from __future__ import annotations

import math

from ..._validation import FloatArray
from .limit import Limit


class DeadZone(Limit):
    """No adaptation while ``‖σ‖₂ < width``: the estimates stop integrating noise once
    tracking is as good as the noise allows (Ioannou & Sun, *Robust Adaptive Control*,
    §8.5.4). The zone is strict: ``‖σ‖ = width`` adapts.

    Args:
        width: The zone's radius in ``σ`` [rad/s], > 0.
    """

    def __init__(self, width: float) -> None:
        self.width = width

    def restrain(
        self,
        current: FloatArray,
        step: FloatArray,
        reference: FloatArray,
        sigma: FloatArray,
        dt: float,
    ) -> bool:
        """``step ← 0`` inside the zone (and no later limit restrains)."""
        if math.sqrt(float(sigma.dot(sigma))) < self.width:
            step[:] = 0.0
            return True
        return False
