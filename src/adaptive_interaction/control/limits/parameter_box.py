"""The parameter box: ``π̂`` projected onto per-entry bounds after each update."""

from __future__ import annotations

import numpy as np

from ..._validation import FloatArray
from .limit import Limit


class ParameterBox(Limit):
    """``lower ≤ π̂ ≤ upper`` by clipping each entry. With a diagonal ``K_π`` this is the
    projection in the ``K_π`` metric, which keeps ``V̇ ≤ −σᵀ K_D σ`` whenever the true
    parameters lie in the box (Ioannou & Sun, §8.5.6); with a full ``K_π`` a safe
    approximation (the estimates stay in bounds, ``V``'s monotone decrease is not kept).

    Args:
        lower, upper: The bounds, read-only arrays of shape (n_params,) (``∓inf``: none).
        names: The parameters' names, for the messages of a value outside.
    """

    def __init__(self, lower: FloatArray, upper: FloatArray, names: tuple[str, ...]) -> None:
        self.lower, self.upper, self.names = lower, upper, names

    def project_parameters(self, parameters: FloatArray) -> None:
        """Clip ``π̂`` into the box, in place (two ufuncs: ``np.clip``'s wrapper is slower)."""
        np.maximum(parameters, self.lower, out=parameters)
        np.minimum(parameters, self.upper, out=parameters)
