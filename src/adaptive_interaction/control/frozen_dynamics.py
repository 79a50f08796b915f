"""``Y π̂`` without the regressor: inverse dynamics on models holding the frozen ``π̂``.

In the contact and fixed phases ``π̂`` does not move (eqs. 14–15), so the torque's model
term is an inverse-dynamics evaluation. With the regressor's polarisation (eq. 2)::

    Y(q, q̇, q̇_r, q̈_r) π̂ = rnea_{5/4 g}(q, (q̇+q̇_r)/2, q̈_r) − rnea_{1/4 g}(q, (q̇−q̇_r)/2, 0)
                          + F̂ q̇_r + F̂_c s(q̇_r)

two RNEA passes on models whose inertias are ``π̂`` and whose gravity is scaled by the
polarisation weights; ``F̂ q̇_r`` (and ``K_D σ``) come from the mixing map.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .._validation import FloatArray
from ..dynamics.regressor import Regressor


class FrozenParameterDynamics:
    """Two RNEA models holding ``π̂`` (write it with :meth:`load`).

    Args:
        regressor: The controller's regressor (its model and parameter layout).
    """

    def __init__(self, regressor: Regressor) -> None:
        model = regressor.model
        self.regressor = regressor
        self._model = model
        self._sum = model.copy()
        self._difference = model.copy()
        self._sum_data = self._sum.createData()
        self._difference_data = self._difference.createData()
        self._zero = np.zeros(model.nv)
        self._coulomb = np.zeros(model.nv)
        #: Whether ``π̂`` has moved since the last :meth:`load` (the models lag behind it).
        self.stale = True

    @property
    def viscous_friction(self) -> FloatArray:
        """``F̂``, shape (nv,) [N m s/rad] (zero when the regressor has no friction column)."""
        if self.regressor.viscous_friction:
            return np.asarray(self._sum.damping, dtype=float)
        return np.zeros(self._model.nv)

    def load(self, parameters: FloatArray) -> None:
        """Write ``π̂`` (shape (n_params,)) into both models."""
        for model, factor in ((self._sum, 1.25), (self._difference, 0.25)):
            self.regressor.apply_parameters(parameters, model)
            gravity = model.gravity
            gravity.linear = factor * self.regressor.gravity  # the regressor's (eq. 2)
            model.gravity = gravity
        self.stale = False

    def evaluate(
        self,
        q: FloatArray,
        dq_r: FloatArray,
        half_sum: FloatArray,
        half_difference: FloatArray,
        ddq_r: FloatArray,
        damping: FloatArray,
        out: FloatArray,
    ) -> None:
        """Write ``Y π̂ + damping`` into ``out`` (nv,) [N m]; ``damping = K_D σ + F̂ q̇_r``,
        ``dq_r = q̇_r`` for the Coulomb term (:mod:`~adaptive_interaction.dynamics.layout`)."""
        np.subtract(
            pin.rnea(self._sum, self._sum_data, q, half_sum, ddq_r),
            pin.rnea(self._difference, self._difference_data, q, half_difference, self._zero),
            out=out,
        )
        out += damping
        if self.regressor.coulomb_friction:
            self.regressor.coulomb_sign(dq_r, out=self._coulomb)
            self._coulomb *= self._sum.friction
            out += self._coulomb
