"""What the controller measures: the plant state, quantised and with seeded noise."""

from __future__ import annotations

import numpy as np

from .._validation import FloatArray


class Sensor:
    """What the controller measures: the plant state, quantised and with seeded noise."""

    def __init__(
        self, encoder_resolution: float, position_noise: float, velocity_noise: float, seed: int
    ) -> None:
        self.resolution = encoder_resolution
        self.position_noise = position_noise
        self.velocity_noise = velocity_noise
        self.rng = np.random.default_rng(seed)
        self.ideal = not (self.resolution or self.position_noise or self.velocity_noise)

    def measure(self, q: FloatArray, dq: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The measured ``(q, q̇)`` of the true state (the same arrays when ideal)."""
        if self.ideal:
            return q, dq
        if self.position_noise:
            q = q + self.rng.normal(0.0, self.position_noise, q.shape)
        if self.resolution:
            q = np.round(q / self.resolution) * self.resolution
        if self.velocity_noise:
            dq = dq + self.rng.normal(0.0, self.velocity_noise, dq.shape)
        return q, dq
