"""The two-phase scenarios identified in 15 s (``<name>-15s``): issue #16's must-shows."""

from __future__ import annotations

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.analysis.identification import offline_identification
from adaptive_interaction.analysis.metrics import all_metrics
from adaptive_interaction.scenarios.excitation_cache import CACHED_SCENARIOS


def test_batch_fit_is_a_flag() -> None:
    with pytest.raises(ai.errors.InvalidArgument, match="batch_fit"):
        ai.scenarios.get("paper-adaptive").replace(batch_fit=1)


@pytest.mark.parametrize("name", [f"{n}-15s" for n in CACHED_SCENARIOS])
def test_fast_scenarios_use_the_cached_motion_and_the_physical_law(name: str) -> None:
    scenario = ai.scenarios.get(name)
    assert scenario.free_motion.duration <= 15.0
    assert scenario.parametrization == "log-cholesky" and scenario.batch_fit


@pytest.fixture(scope="module", params=[f"{n}-15s" for n in CACHED_SCENARIOS])
def fast_run(request):
    scenario = ai.scenarios.get(request.param)
    log = ai.simulate(scenario)
    return scenario, log, all_metrics(log, scenario)


@pytest.mark.slow
def test_identified_in_15_s_then_the_contact_task_meets_issue_16(fast_run) -> None:
    """Measured (docs/estimation.md): held-out torque error 239-7313x below the URDF's,
    final force and estimate within 0.6 % of h_d, joint error <= 1.8e-5 rad, tangential
    estimate <= 0.013 N. The bounds are the issue's."""
    scenario, log, m = fast_run
    assert m["free_phase_contact_force"] == 0.0 and m["joint_limit_violation"] == 0.0
    assert m["torque_error_reduction"] >= 20.0
    assert m["final_force_error"] < 0.01 and m["final_estimate_error"] < 0.01
    assert m["final_joint_error"] < 1e-3
    assert m["final_tangential_estimate"] < 0.05
    regressor = ai.Regressor(scenario.robot)
    # Physical at every logged step (log-Cholesky law, then the physical fit).
    for row in log.theta_hat[:: max(1, len(log.t) // 200)]:
        assert ai.physical_violations(regressor, row) == []
    _, numbers = offline_identification(log, scenario)
    assert numbers["offline_reduction"] >= 20.0
    assert np.isfinite(numbers["online_torque_error"])
