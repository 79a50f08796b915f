"""The buffers a control step owns: the error vectors, ``Y_aᵀ``, ``π̂_a`` and ``τ``.

One allocation at construction, none per step. The rows of one array hold ``Y_aᵀ``
(eq. 4), ``[Yᵀ; S J; (K_D σ)ᵀ]``, followed by the mixing map's outputs, laid out so that the
map's first block, ``K_D σ``, is ``Y_aᵀ``'s last row: it multiplies the trailing 1 of
``π̂_a = [π̂; ĥ; 1]``, and the torque (7) is the one product ``u = Y_a π̂_a``.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .._validation import FloatArray
from .estimate import AugmentedEstimate
from .mixing import BLOCKS, ErrorMixing


class StepBuffers:
    """Everything one step reads and writes, preallocated.

    Args:
        model: The controller's Pinocchio model.
        n_params: ``p``, the number of dynamic parameters.
        n_wrench: ``r``, the number of estimated wrench components.

    Attributes:
        mixing: :class:`~.mixing.ErrorMixing`, whose blocks are ``σ``, ``q̇_r``, ``q̈_r``,
            ... (nv,) each.
        Y_aT: ``Y_aᵀ``, shape (p + r + 1, nv); ``Y_T`` its first p rows (``Yᵀ``),
            ``JS_rows`` the next r (``S J``).
        estimate: ``π̂_a`` with its proposal and increments (:class:`~.estimate.AugmentedEstimate`).
        tau: Where the step writes the torque ``u`` (nv,) [N m].
        JS: Where ``S J`` is gathered when its rows are not contiguous (r, nv).
        product: Scratch (nv,) for ``Jᵀ Sᵀ ĥ`` [N m].
    """

    def __init__(self, model: pin.Model, n_params: int, n_wrench: int) -> None:
        nv, p, r = model.nv, n_params, n_wrench
        n_a = p + r + 1
        rows = np.zeros((n_a - 1 + len(BLOCKS), nv))
        self.Y_aT = rows[:n_a]
        self.Y_T, self.JS_rows = rows[:p], rows[p : n_a - 1]
        self.mixing = ErrorMixing(model, rows[n_a - 1 :].reshape(-1))
        self.estimate = AugmentedEstimate(p, r)
        self.tau = np.zeros(nv)
        self._returned = np.zeros(nv)
        self.JS = np.zeros((r, nv))
        self._JS_spare = np.zeros((r, nv))
        self.product = np.zeros(nv)

    def return_torque(self) -> FloatArray:
        """The step's torque, to return; the next step writes into the other of two
        buffers, so a step that fails leaves the torque returned last as it was."""
        tau = self.tau
        self.tau, self._returned = self._returned, tau
        return tau

    def keep_wrench_jacobian(self, JS: FloatArray) -> FloatArray:
        """``S J`` of a step that succeeded, to keep: when it was gathered into :attr:`JS`,
        the next step gathers into the other of two buffers (a failed step leaves it)."""
        if JS is self.JS:
            self.JS, self._JS_spare = self._JS_spare, JS
        return JS
