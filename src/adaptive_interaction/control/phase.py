"""Which estimation law the controller runs (the paper's phases, eqs. 8, 14–15)."""

from __future__ import annotations

from enum import Enum
from typing import Any

from ..errors import InvalidArgument


class Phase(str, Enum):
    """Which estimation law runs."""

    FREE = "free"
    """Law (8): the dynamic parameters and the wrench adapt."""
    CONTACT = "contact"
    """Laws (14)–(15): parameters frozen, only the wrench adapts."""
    FIXED = "fixed"
    """No adaptation: a fixed-parameter Slotine–Li controller."""
    IDENTIFY = "identify"
    """Law (8) on ``π̂`` alone, ``ĥ`` held: identification in free space, where ``h = 0``
    is known. (In law (8) proper the wrench block absorbs a payload's weight, which is
    statically identical to a constant force at the tip; see docs/estimation.md.)"""

    @classmethod
    def parse(cls, value: Any, argument: str = "phase") -> Phase:
        """Return the phase named by ``value`` (a :class:`Phase` or its string)."""
        try:
            return cls(value)
        except ValueError as error:
            raise InvalidArgument(
                argument, f"one of {[p.value for p in cls]}", repr(value)
            ) from error
