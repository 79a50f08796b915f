"""The registered two-phase scenarios identify in 15 s (issue #16).

:func:`fast_identification` takes a two-phase scenario built on a random exciting motion
(:func:`~.paper.paper_identification_random`,
:func:`~.table_identification.table_identification_scenario`) and replaces its
identification motion by the cached optimal one (:mod:`.excitation_cache`: 15 s, Fourier
coefficients minimising the condition number of the normalised base information matrix
under the joint, torque and surface limits) and its law by the log-Cholesky one
(``parametrization="log-cholesky"``: ``π̂`` physical at every step), with ``K_π`` from the
information matrix of the new motion and one regularisation for every arm (no per-arm
value). As the motion ends, ``π̂`` is replaced by the physically consistent least-squares
fit of the run's own free-motion data (``batch_fit``). Law (8) alone gets the held-out
torque error 6–42× below the URDF's in 15 s (xArm7 5.8×, Panda 22×, paper arm 42×). The
fit on the same data gets it 240–2e5× below (docs/estimation.md).

``paper-adaptive`` and ``<arm>-table-adaptive`` are registered this way; the random-motion
scenarios they start from (60–120 s of motion) are not registered and stay available for
comparisons.
"""

from __future__ import annotations

import numpy as np

from ..control import Gains, adaptation_gain
from ..dynamics.regressor import Regressor
from ..simulation import Scenario
from .excitation_cache import cached_trajectory

#: Samples of the motion for the information matrix of ``K_π``.
GAIN_SAMPLES = 3000


def fast_identification(
    base: Scenario,
    name: str,
    description: str,
    rate: float,
    regularization: float | None = None,
    weighted: bool = False,
) -> Scenario:
    """``base`` with the cached 15 s optimal motion of ``name`` and the log-Cholesky law.

    Args:
        base: A two-phase scenario (a free identification motion, then the task).
        name: The registered name: the cache key (:data:`.excitation_cache.CACHED_SCENARIOS`)
            and the returned scenario's name.
        description: The returned scenario's one-line description.
        rate: ``K_π = M / rate`` (:func:`~adaptive_interaction.control.adaptation_gain`).
        regularization: Its relative floor on the normalised information matrix
            (``None``: the function's default).
        weighted: Weight the information matrix by ``(K_D + F)⁻¹`` (as
            :func:`~.table_identification.table_identification_scenario` does).
    """
    robot = base.robot
    free = cached_trajectory(name, None if robot.nq == robot.nv else robot.model)
    samples = [free.sample(t) for t in np.linspace(0.0, free.duration, GAIN_SAMPLES)]
    weights = None
    if weighted:
        weights = 1.0 / (np.broadcast_to(base.gains.k_d, (robot.nv,)) + robot.model.damping)
    information = Regressor(robot).information_matrix(samples, weights)
    if regularization is None:
        k_pi = adaptation_gain(information, rate)
    else:
        k_pi = adaptation_gain(information, rate, regularization)
    gains = base.gains
    return base.replace(
        name=name,
        description=description,
        free_motion=free,
        parametrization="log-cholesky",
        batch_fit=True,
        gains=Gains(k_d=gains.k_d, lam=gains.lam, k_pi=k_pi, k_h=gains.k_h),
    )
