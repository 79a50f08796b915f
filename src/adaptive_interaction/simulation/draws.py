"""Seeded random draws handed out one per control step, drawn a block at a time.

A NumPy ``Generator`` fills an array one element after another from its stream, so one
call for a block of ``n`` steps gives the same numbers, in the same order, as ``n`` calls
of one step each (``rng.normal(0, σ, m)`` is ``σ`` times ``rng.standard_normal(m)``). A
call costs about 2 µs whatever its size; a row of a block costs about 0.1 µs.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Generic, TypeVar

#: Control steps drawn per block.
BLOCK_STEPS = 1024

Row = TypeVar("Row")


class BlockDraws(Generic[Row]):
    """The rows of ``draw(BLOCK_STEPS)``, one per :meth:`next`, a new block when used up.

    Args:
        draw: ``draw(n)`` returns ``n`` rows (a sequence: an array's rows or a list of
            floats), drawing from the caller's seeded generator.
    """

    def __init__(self, draw: Callable[[int], list[Row]]) -> None:
        self._draw = draw
        self._rows: list[Row] = []
        self._next = 0

    def next(self) -> Row:
        """This step's row."""
        if self._next == len(self._rows):
            self._rows, self._next = self._draw(BLOCK_STEPS), 0
        row = self._rows[self._next]
        self._next += 1
        return row
