"""Random step inputs ``(q, q̇, q_d, q̇_d, q̈_d)`` shared by the safeguard and bumpless tests."""

from __future__ import annotations

import numpy as np


def step_inputs(nv: int, seed: int = 0) -> tuple[np.ndarray, ...]:
    """``q`` uniform in [-1, 1] rad, ``q_d = q + 0.05`` rad, the rest standard normal."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1, 1, nv)
    return q, rng.normal(size=nv), q + 0.05, rng.normal(size=nv), rng.normal(size=nv)
