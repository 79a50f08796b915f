"""The online estimate beside an offline fit of the same free-phase data.

The free phase of a two-phase run records ``(q, q̇, τ)`` while law (8) adapts ``π̂``.
:func:`offline_identification` fits the same samples offline
(:func:`~adaptive_interaction.estimation.offline_fit`: weighted least squares on the base
parameters, then a physically consistent ``π̂``) and compares, on the held-out motion of
:func:`~.identification_metrics.identification_metrics`, the RMS torque error of the
initial model (the URDF), the online estimate at the end of the free phase and the offline
fit.
:func:`write_identified_urdf` exports whichever of the two is physical and predicts the
held-out torque better (the offline fit was 470× better than law (8)'s estimate on an
SO-100 carrying 0.3 kg; on ``paper-adaptive`` the two agree to 2e-5).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..dynamics import Regressor, physical_violations, write_urdf
from ..errors import InvalidArgument
from ..estimation import (
    OfflineFit,
    identification_cutoff,
    identification_samples,
    offline_fit,
)
from ..simulation import Log, Scenario
from .identification_metrics import held_out_trajectory, torque_prediction_error

__all__ = ["offline_identification", "write_identified_urdf"]


def _online_estimate(log: Log, scenario: Scenario) -> np.ndarray:
    end = round(scenario.free_duration / scenario.dt) - 1
    return np.asarray(log.theta_hat[end])


def offline_identification(log: Log, scenario: Scenario) -> tuple[OfflineFit, dict[str, float]]:
    """Fit the free-phase samples offline; held-out torque errors initial / online / offline.

    Samples: the exciting motion (``t < T``), zero-phase filtered as the in-loop fit takes
    them (:func:`~adaptive_interaction.estimation.identification_samples`, at
    :func:`~adaptive_interaction.estimation.identification_cutoff`; the Coulomb sign in
    parallel), of the logged (true) state.

    Returns:
        The :class:`OfflineFit` and ``initial_torque_error``, ``online_torque_error``,
        ``offline_torque_error`` [N m] (RMS on the held-out motion), their reductions
        ``online_reduction``, ``offline_reduction`` (initial / each), and
        ``offline_condition`` (of the weighted base regressor).

    Raises:
        InvalidArgument: The scenario has no free motion.
    """
    free = scenario.identification.free_motion
    if free is None:
        raise InvalidArgument(
            "scenario", "a two-phase scenario (with a free motion)", scenario.name
        )
    rows = np.flatnonzero(log.t < free.duration)
    regressor = Regressor(scenario.robot)
    t = log.t[rows]
    samples = identification_samples(
        t,
        log.q[rows],
        log.dq[rows],
        log.tau[rows],
        identification_cutoff(t, log.ddq_d[rows]),
        model=scenario.robot.model,
        coulomb_velocity=regressor.coulomb_velocity if regressor.coulomb_friction else None,
    )
    fit = offline_fit(
        regressor,
        samples.q,
        samples.dq,
        samples.ddq,
        samples.tau,
        coulomb=samples.coulomb,
    )
    truth = regressor.parameters_of(scenario.plant_model.model)
    held_out = held_out_trajectory(scenario)
    initial = torque_prediction_error(regressor, log.theta_hat[0], truth, held_out)
    online = torque_prediction_error(regressor, _online_estimate(log, scenario), truth, held_out)
    offline = torque_prediction_error(regressor, fit.parameters, truth, held_out)
    return fit, {
        "initial_torque_error": initial,
        "online_torque_error": online,
        "offline_torque_error": offline,
        "online_reduction": initial / max(online, 1e-300),
        "offline_reduction": initial / max(offline, 1e-300),
        "offline_condition": fit.condition,
    }


def write_identified_urdf(
    log: Log,
    scenario: Scenario,
    path: Path,
    fit: tuple[OfflineFit, dict[str, float]] | None = None,
) -> tuple[Path, str]:
    """Write the identified model of a two-phase run to ``path`` (URDF + SRDF).

    Of the online estimate at the end of the free phase and the offline fit, the one with
    the smaller held-out torque error among the physical ones (the offline fit when
    neither is). ``fit`` is :func:`offline_identification`'s result, computed when not
    given. Returns the path and which estimate was written (``"online"`` or
    ``"offline"``).
    """
    regressor = Regressor(scenario.robot)
    offline, numbers = offline_identification(log, scenario) if fit is None else fit
    candidates = {
        "online": (_online_estimate(log, scenario), numbers["online_torque_error"]),
        "offline": (offline.parameters, numbers["offline_torque_error"]),
    }
    physical = [k for k, (pi, _) in candidates.items() if not physical_violations(regressor, pi)]
    which = min(physical, key=lambda k: candidates[k][1]) if physical else "offline"
    return write_urdf(scenario.robot, candidates[which][0], path, regressor=regressor), which
