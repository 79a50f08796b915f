"""The torque limit: ``|u_i| ≤ limit_i``, with adaptation paused on saturated steps."""

from __future__ import annotations

import numpy as np

from ..._validation import FloatArray
from .limit import Limit


class TorqueLimit(Limit):
    """``u`` clipped to ``±limit``. The proof of (9)–(10) needs the torque of (7) to be
    applied; a clipped torque leaves a ``σ`` that no parameter change can remove, and
    integrating it winds the estimates up (the adaptive analogue of integrator windup), so
    a step that saturates does not adapt.

    Args:
        limit: ``limit_i`` [N m], a read-only array of shape (nv,) (``inf``: none).
    """

    def __init__(self, limit: FloatArray) -> None:
        self.limit = limit
        self._negative = -limit
        # Python floats: two ufuncs and any() cost more than this loop on 2–7 joints (a
        # NaN exceeds nothing, as with NumPy's comparison).
        self._limits = limit.tolist()

    def exceeds(self, tau: FloatArray) -> bool:
        """Whether ``|tau_i| > limit_i`` for some joint."""
        for value, limit in zip(tau.tolist(), self._limits, strict=True):
            if abs(value) > limit:
                return True
        return False

    def saturate(self, tau: FloatArray) -> None:
        """Clip ``tau`` to ``±limit``, in place."""
        np.minimum(tau, self.limit, out=tau)
        np.maximum(tau, self._negative, out=tau)
