"""A wrench ball: the estimated force (or moment) projected onto ``‖·‖ ≤ bound``."""

from __future__ import annotations

import math

from ..._validation import FloatArray
from .limit import Limit


class WrenchBall(Limit):
    """``‖ĥ_rows‖₂ ≤ bound``, radially: outside the ball the part is scaled to the sphere
    (same direction), inside it is untouched.

    Args:
        rows: The part's entries of ``ĥ`` (the force or the moment components): a slice
            when contiguous (a view), else a list.
        bound: The ball's radius [N or N m], > 0.
    """

    def __init__(self, rows: slice | list[int], bound: float) -> None:
        self.rows, self.bound = rows, bound

    def __repr__(self) -> str:
        return f"WrenchBall(rows={self.rows}, bound={self.bound:g})"

    def project_wrench(self, wrench: FloatArray) -> None:
        """Scale ``ĥ[rows]`` onto the sphere if it lies outside, in place."""
        part = wrench[self.rows]
        norm = math.sqrt(float(part.dot(part)))
        if norm > self.bound:
            wrench[self.rows] = part * (self.bound / norm)
