"""The full method (identify, then press) under the sensors of a real arm.

Velocity noise of a differentiated encoder (1e-3 and 2e-3 rad/s), an encoder's resolution
(1e-4 rad) and a sample of delay. The set point must hold over the last second as its
mean, within 2 % of ``h_d`` on the paper arm and 1 % on the large arms: with the exact
model the controller alone holds the paper arm's mean within 1.1 % at 2e-3 rad/s over
five seeds (the noise moves the mean of one second by that much), and the identification
must add little to it. The estimate's error must lie inside the bound the run reports.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.analysis.metrics import contact_metrics, normal_component


def final_means(log: ai.Log, scenario: ai.Scenario) -> tuple[float, float]:
    """Mean true normal force and ``|mean n·(ĥ − h)|`` over the last second [N] (the bias
    of the estimate, which its model bound bounds; its noise averages out)."""
    final = log.t >= log.t[-1] - 1.0
    normal = scenario.task.contact.normal
    true = normal_component(log.h[final], normal)
    estimate = normal_component(log.h_hat[final], normal)
    return float(np.mean(true)), abs(float(np.mean(estimate - true)))


@pytest.mark.slow
@pytest.mark.parametrize(
    "sensing",
    [
        {"velocity_noise": 1e-3},
        {"velocity_noise": 2e-3},
        {"encoder_resolution": 1e-4},
        {"velocity_noise": 1e-3, "encoder_resolution": 1e-4, "measurement_delay": 1},
    ],
    ids=["noise-1e-3", "noise-2e-3", "resolution-1e-4", "noise-resolution-delay"],
)
def test_paper_adaptive_holds_the_force_under_real_sensors(sensing: dict) -> None:
    """Measured: 0.48 %, 1.0 %, 0.14 %, 0.26 % off (84 % at 1e-3 rad/s and 5.5 % with the
    delay before the fit was filtered and aligned)."""
    sensing = dict(sensing)
    delay = sensing.pop("measurement_delay", 0)
    scenario = ai.scenarios.get("paper-adaptive").replace(**sensing)
    if delay:
        faults = dataclasses.replace(scenario.faults, measurement_delay=delay)
        scenario = scenario.replace(faults=faults)
    log = ai.simulate(scenario)
    force, estimate_error = final_means(log, scenario)
    assert abs(force - scenario.task.desired_force) < 0.02 * scenario.task.desired_force
    bound = contact_metrics(log, scenario)["final_error_bound"]
    assert 0.0 < estimate_error <= bound
    # The approach after the fit holds π̂: the contact phase runs on the fit.
    identified = round(scenario.identification.free_motion.duration / scenario.dt) + 1
    np.testing.assert_array_equal(log.theta_hat[identified], log.theta_hat[-1])


@pytest.mark.slow
@pytest.mark.parametrize("arm", ["panda", "ur5", "kinova", "xarm7"])
def test_every_table_arm_holds_the_force_at_1e_3(arm: str) -> None:
    """Measured: Panda 0.03 %, UR5 0.00 %, Kinova 0.03 %, xArm7 0.26 % off (the xArm7's
    law (8) diverged during the motion before the scenarios ran inside the parameter
    box)."""
    scenario = ai.scenarios.get(f"{arm}-table-adaptive").replace(velocity_noise=1e-3)
    log = ai.simulate(scenario)
    force, estimate_error = final_means(log, scenario)
    assert abs(force - scenario.task.desired_force) < 0.01 * scenario.task.desired_force
    assert estimate_error <= contact_metrics(log, scenario)["final_error_bound"]


@pytest.mark.slow
def test_a_fit_that_does_not_predict_better_is_refused() -> None:
    """No payload and π̂ held during the motion: the URDF the controller starts from is
    exact, so a fit of noisy data cannot predict held-out torque better. The run warns
    and keeps the URDF's π̂ (exact drives stated: no drives' term in the bound either)."""
    scenario = ai.scenarios.get("paper-adaptive")
    scenario = scenario.replace(
        plant_robot=scenario.robot,
        velocity_noise=1e-3,
        free_phase=ai.Phase.FIXED,
        torque_accuracy=0.0,
    )
    with pytest.warns(ai.errors.IdentificationRejected, match="keeps the current estimate"):
        log = ai.simulate(scenario)
    np.testing.assert_array_equal(log.theta_hat[-1], log.theta_hat[0])
    assert np.all(log.h_model_bound == 0.0)  # no covariance, and no stated uncertainty


@pytest.mark.slow
def test_a_stated_model_uncertainty_bounds_a_wrong_prior() -> None:
    """The one-phase paper task from a prior whose bodies are 1 % heavier: with the
    accuracy stated (1 %), the error of the estimate lies inside the bound it reports."""
    scenario = ai.scenarios.get("paper")
    regressor = ai.Regressor(scenario.robot)
    prior = regressor.true_parameters()
    prior[: regressor.n_inertial] *= 1.01
    scenario = scenario.replace(initial_parameters=prior, model_uncertainty=0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ai.errors.IdentificationRejected)
        log = ai.simulate(scenario)
    _, estimate_error = final_means(log, scenario)
    assert 0.01 * scenario.task.desired_force < estimate_error  # the prior's error shows
    assert estimate_error <= contact_metrics(log, scenario)["final_model_bound"]


def test_model_uncertainty_is_checked() -> None:
    with pytest.raises(ai.InvalidArgument, match="model_uncertainty"):
        ai.scenarios.get("paper").replace(model_uncertainty=-0.1)
