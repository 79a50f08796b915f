"""Two-phase scenarios that identify in 15 s: ``<scenario>-15s`` (issue #16).

Each takes a registered two-phase scenario (``paper-adaptive``, ``<arm>-table-adaptive``)
and replaces its identification motion by the cached optimal one
(:mod:`.excitation_cache`: 15 s, Fourier coefficients minimising the condition number of the
normalised base information matrix under the joint, torque and surface limits) and its law
by the log-Cholesky one (``parametrization="log-cholesky"``: ``π̂`` physical at every
step), with ``K_π`` from the information matrix of the new motion and one regularisation
for every arm (no per-arm value). As the motion ends, ``π̂`` is replaced by the physically
consistent least-squares fit of the run's own free-motion data (``batch_fit``). Law (8)
alone gets the held-out torque error 6–42× below the URDF's in 15 s (xArm7 5.8×, Panda 22×,
paper arm 42×). The fit on the same data gets it 240–2e5× below (docs/estimation.md).
"""

from __future__ import annotations

import numpy as np

from ..control import Gains, adaptation_gain
from ..dynamics.regressor import Regressor
from ..simulation import Scenario
from .excitation_cache import CACHED_SCENARIOS, cached_trajectory
from .paper import PAPER_ADAPTATION_RATE
from .registry import get, register
from .table_identification import TABLE_ADAPTATION_RATE, TABLE_REGULARIZATION

#: Samples of the motion for the information matrix of ``K_π``.
GAIN_SAMPLES = 3000


def fast_identification(name: str) -> Scenario:
    """Scenario ``name`` (a cached two-phase one) with the 15 s optimal motion and the
    log-Cholesky law (module docstring)."""
    scenario = get(name)
    robot = scenario.robot
    free = cached_trajectory(name, None if robot.nq == robot.nv else robot.model)
    samples = [free.sample(t) for t in np.linspace(0.0, free.duration, GAIN_SAMPLES)]
    regressor = Regressor(robot)
    if name == "paper-adaptive":
        k_pi = adaptation_gain(regressor.information_matrix(samples), PAPER_ADAPTATION_RATE)
    else:
        # As table_identification_scenario: weighted by (K_D + F)⁻¹.
        weights = 1.0 / (np.broadcast_to(scenario.gains.k_d, (robot.nv,)) + robot.model.damping)
        information = regressor.information_matrix(samples, weights)
        k_pi = adaptation_gain(information, TABLE_ADAPTATION_RATE, TABLE_REGULARIZATION)
    gains = scenario.gains
    return scenario.replace(
        name=f"{name}-15s",
        description=f"{scenario.description}; 15 s optimal motion, log-Cholesky law",
        free_motion=free,
        parametrization="log-cholesky",
        batch_fit=True,
        gains=Gains(k_d=gains.k_d, lam=gains.lam, k_pi=k_pi, k_h=gains.k_h),
    )


def _register(name: str) -> None:
    @register(f"{name}-15s", f"As {name}, identified in 15 s (optimal motion, log-Cholesky)")
    def factory() -> Scenario:
        return fast_identification(name)


for _name in CACHED_SCENARIOS:
    _register(_name)
