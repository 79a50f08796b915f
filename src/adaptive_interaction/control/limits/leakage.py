"""Leakage (σ-modification): the adapting estimates decay toward where they started."""

from __future__ import annotations

import numpy as np

from ..._validation import FloatArray
from .limit import Limit


class Leakage(Limit):
    """``π̂̇_a = K_πa⁻¹ Y_aᵀ σ − ρ (π̂_a − π̂_a(0))``: input-to-state stability against
    bounded disturbances, at the price of a bias ``∝ ρ`` (Ioannou & Sun, §8.5.3).

    Args:
        rate: ``ρ`` [1/s], > 0 (well below the adaptation rate).
        size: The longest estimate restrained (p + r): the scratch buffer's size.
    """

    def __init__(self, rate: float, size: int) -> None:
        self.rate = rate
        self._buffer = np.zeros(size)
        self._views: dict[int, FloatArray] = {}

    def restrain(
        self,
        current: FloatArray,
        step: FloatArray,
        reference: FloatArray,
        sigma: FloatArray,
        dt: float,
    ) -> bool:
        """``step −= ρ dt (current − reference)``, in place."""
        size = len(step)
        buffer = self._views.get(size)
        if buffer is None:  # a view per estimate's length, made once
            buffer = self._views[size] = self._buffer[:size]
        np.subtract(current, reference, out=buffer)
        buffer *= self.rate * dt
        step -= buffer
        return False
