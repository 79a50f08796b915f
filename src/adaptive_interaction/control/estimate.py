"""The augmented estimate ``π̂_a = [π̂; ĥ; 1]`` of eq. (4), with its spare buffers.

A step writes its proposal into the spare buffers and :meth:`AugmentedEstimate.commit_parameters`
or :meth:`AugmentedEstimate.commit_wrench` makes it current only once the torque is known
to be finite, so a failed step leaves the estimates unchanged. The trailing 1 multiplies
``K_D σ`` (the last row of ``Y_aᵀ``), so that the torque (7) is one product ``Y_a π̂_a``.
"""

from __future__ import annotations

import numpy as np

from .._validation import FloatArray


class AugmentedEstimate:
    """``π̂_a`` (p + r + 1,), its proposal, and the wrench increments.

    Args:
        n_params: ``p``, the number of dynamic parameters.
        n_wrench: ``r``, the number of estimated wrench components.
    """

    def __init__(self, n_params: int, n_wrench: int) -> None:
        p, r = n_params, n_wrench
        n_a = p + r + 1
        self.n_params, self.n_wrench = p, r
        #: ``π̂_a`` in force, and the proposal of the running step (law 8).
        self.current, self.proposed = np.zeros(n_a), np.zeros(n_a)
        #: The step's increment of ``π̂_a`` and its gradient ``dt Y_aᵀ σ``.
        self.step, self.gradient = np.zeros(n_a), np.zeros(n_a)
        #: The proposed ``ĥ`` of law (15), its increment, and the last committed increment.
        self.wrench_proposed, self.wrench_step = np.zeros(r), np.zeros(r)
        self.wrench_increment = np.zeros(r)
        #: ``π̂`` (p,) and ``S ĥ`` (r,) [N, N m]: views of :attr:`current` (they follow it
        #: when a commit swaps the buffers, so the hot path never slices).
        self.parameters, self.wrench = self.current[:p], self.current[p:-1]
        #: ``[π̂; ĥ]`` (p + r,) of :attr:`current` and :attr:`proposed` (they follow the swaps
        #: too), and of :attr:`step`.
        self.estimates, self.proposed_estimates = self.current[:-1], self.proposed[:-1]
        self.step_estimates, self._step_wrench = self.step[:-1], self.step[p:-1]
        self._spare_views = (self.proposed[:p], self.proposed[p:-1])
        #: ``π̂`` and ``S ĥ`` of :attr:`proposed` (they follow the swaps).
        self.proposed_parameters, self.proposed_wrench = self._spare_views

    def reset(self, parameters: FloatArray, wrench: FloatArray) -> None:
        """Set ``π̂`` (p,) and ``S ĥ`` (r,); no increment."""
        p = self.n_params
        self.current[:p] = parameters
        self.current[p:-1] = wrench
        self.current[-1] = self.proposed[-1] = 1.0
        self.wrench_increment[:] = 0.0

    def commit_parameters(self) -> None:
        """Law (8) ran: the proposal becomes ``π̂_a``."""
        self.current, self.proposed = self.proposed, self.current
        self.estimates, self.proposed_estimates = self.proposed_estimates, self.estimates
        spare = (self.parameters, self.wrench)
        self.parameters, self.wrench = self._spare_views
        self._spare_views = spare
        self.proposed_parameters, self.proposed_wrench = spare
        self.wrench_increment[...] = self._step_wrench

    def commit_wrench(self) -> None:
        """Law (15) ran: the proposed ``ĥ`` becomes current (``π̂`` held)."""
        self.wrench[...] = self.wrench_proposed
        self.wrench_increment, self.wrench_step = self.wrench_step, self.wrench_increment

    def hold(self) -> None:
        """Nothing adapted this step."""
        self.wrench_increment[:] = 0.0
