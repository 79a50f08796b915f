"""What the controller measures: the plant state, quantised and with seeded noise."""

from __future__ import annotations

import numpy as np

from .._validation import FloatArray
from .draws import BlockDraws


class Sensor:
    """What the controller measures: the plant state, quantised and with seeded noise.

    The noise is drawn in blocks of steps (:mod:`.draws`): the same numbers as one
    ``rng.normal`` per step, position then velocity, from ``default_rng(seed)``. (A block
    is drawn ahead: an ``rng`` replaced mid-run takes effect at the next block; a noise
    level changed mid-run starts a new block at once.)
    """

    def __init__(
        self, encoder_resolution: float, position_noise: float, velocity_noise: float, seed: int
    ) -> None:
        self.resolution = encoder_resolution
        self.position_noise = position_noise
        self.velocity_noise = velocity_noise
        self.rng = np.random.default_rng(seed)
        self._noise: BlockDraws[tuple[FloatArray, FloatArray]] | None = None
        self._layout: tuple[int, int, float, float] | None = None

    @property
    def ideal(self) -> bool:
        """Whether the measurement is the true state (no quantisation, no noise, now)."""
        return not (self.resolution or self.position_noise or self.velocity_noise)

    def measure(self, q: FloatArray, dq: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The measured ``(q, q̇)`` of the true state (the same arrays when ideal)."""
        if self.ideal:
            return q, dq
        layout = (len(q), len(dq), self.position_noise, self.velocity_noise)
        if self._noise is None or layout != self._layout:  # (a setting changed: new blocks)
            self._noise, self._layout = self._noise_draws(len(q), len(dq)), layout
        q_noise, dq_noise = self._noise.next()
        if self.position_noise:
            q = q + q_noise
        if self.resolution:
            q = np.rint(q / self.resolution) * self.resolution  # (np.round: 1.5 µs more)
        if self.velocity_noise:
            dq = dq + dq_noise
        return q, dq

    def _noise_draws(self, nq: int, nv: int) -> BlockDraws[tuple[FloatArray, FloatArray]]:
        """Per step: ``nq`` position then ``nv`` velocity normals, each part drawn only if
        its noise is on (scaled by its standard deviation)."""
        nq_drawn = nq if self.position_noise else 0
        nv_drawn = nv if self.velocity_noise else 0

        def draw(steps: int) -> list[tuple[FloatArray, FloatArray]]:
            normals = self.rng.standard_normal((steps, nq_drawn + nv_drawn))
            q_noise = normals[:, :nq_drawn] * self.position_noise
            dq_noise = normals[:, nq_drawn:] * self.velocity_noise
            return list(zip(q_noise, dq_noise, strict=True))

        return BlockDraws(draw)
