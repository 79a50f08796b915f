"""Offline identification: weighted least squares on base parameters, then a physical π̂."""

from __future__ import annotations

import json

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.analysis.identification import offline_identification
from adaptive_interaction.analysis.identification_metrics import torque_prediction_error
from adaptive_interaction.dynamics import BaseParameters
from adaptive_interaction.estimation import joint_accelerations, offline_fit


def _data(robot: ai.Robot, truth: np.ndarray, noise: float) -> tuple[np.ndarray, ...]:
    regressor = ai.Regressor(robot)
    motion = ai.reference.ExcitingTrajectory.random((0.7, -1.6), 20.0, 0.8, 1.0, 2, seed=1)
    states = [motion.sample(t) for t in np.linspace(0.0, 20.0, 800)]
    q, dq, ddq = (np.array([s[i] for s in states]) for i in range(3))
    tau = np.array([regressor(*s[:2], s[1], s[2]) @ truth for s in states])
    tau += np.random.default_rng(0).normal(scale=noise, size=tau.shape)
    return q, dq, ddq, tau


def test_exact_data_gives_the_true_base_parameters_and_a_physical_fit() -> None:
    robot = ai.load_robot("paper_2dof")
    regressor = ai.Regressor(robot)
    plant = robot.with_payload(0.5, center=(0.03, 0.0, 0.0))
    truth = regressor.parameters_of(plant.model)
    base = BaseParameters.of(regressor)
    fit = offline_fit(regressor, *_data(robot, truth, 0.0), base=base)
    # Exact torques: least squares is exact up to the conditioning (~10) times rounding.
    np.testing.assert_allclose(fit.base_parameters, base.project(truth), rtol=1e-8, atol=1e-10)
    assert ai.dynamics.physical_violations(regressor, fit.parameters) == []
    # The physical fit reproduces the torques to the solver's tolerance (1e-8 of 10 N m).
    assert fit.physical_residual < 1e-6


def test_noisy_data_identifies_the_payload_on_held_out_motion() -> None:
    robot = ai.load_robot("paper_2dof")
    regressor = ai.Regressor(robot)
    truth = regressor.parameters_of(robot.with_payload(0.5, center=(0.03, 0.0, 0.0)).model)
    fit = offline_fit(regressor, *_data(robot, truth, 0.01))
    np.testing.assert_allclose(fit.joint_noise, 0.01, rtol=0.15)  # 800 samples: ±5 % σ
    held_out = ai.reference.ExcitingTrajectory.random((0.7, -1.6), 10.0, 0.4, 1.3, 3, seed=101)
    initial = torque_prediction_error(regressor, regressor.true_parameters(), truth, held_out)
    offline = torque_prediction_error(regressor, fit.parameters, truth, held_out)
    # σ = 0.01 N m over 1600 rows and 9 base parameters: the estimate's torque error is
    # about σ √(9 / 1600) ≈ 1e-3 N m; the payload's is ~6 N m.
    assert offline < 5e-3 < 1.0 < initial


def test_joint_accelerations_are_exact_on_a_quadratic_velocity() -> None:
    t = np.linspace(0.0, 1.0, 11)
    dq = np.stack([t**2, 3.0 * t], axis=1)
    np.testing.assert_allclose(
        joint_accelerations(t, dq)[1:-1], np.stack([2 * t, 3 + 0 * t], 1)[1:-1]
    )


def test_wrong_shapes_are_refused() -> None:
    regressor = ai.Regressor(ai.load_robot("paper_2dof"))
    with pytest.raises(ai.errors.InvalidArgument, match="tau"):
        offline_fit(
            regressor, np.zeros((50, 2)), np.zeros((50, 2)), np.zeros((50, 2)), np.zeros((50, 3))
        )
    with pytest.raises(ai.errors.InvalidArgument, match="dq"):
        joint_accelerations(np.zeros(2), np.zeros((2, 2)))


@pytest.mark.slow
def test_two_phase_run_writes_the_identified_model(tmp_path) -> None:
    """``run paper-adaptive``: the offline fit beside the online estimate, and
    ``identified.urdf`` whose parameters are the one of the two (both physical) that
    predicts the held-out torque better."""
    from adaptive_interaction.cli import main

    out = tmp_path / "run"
    assert main(["run", "paper-adaptive", "--out", str(out), "--no-progress"]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    offline = metrics["offline_identification"]
    better = min(("online", "offline"), key=lambda k: offline[f"{k}_torque_error"])
    assert offline["urdf_estimate"] == better
    # The target: held-out torque error at least 20x below the initial model's, both ways.
    assert offline["online_reduction"] > 20.0 and offline["offline_reduction"] > 20.0
    scenario = ai.scenarios.get("paper-adaptive")
    log = ai.Log.load(out / "log.npz")
    end = round(scenario.free_duration / scenario.dt) - 1
    loaded = ai.Regressor(ai.load_robot(out / "identified.urdf")).true_parameters()
    written = (
        log.theta_hat[end]
        if better == "online"
        else offline_identification(log, scenario)[0].parameters
    )
    np.testing.assert_allclose(loaded, written, rtol=1e-9, atol=1e-12)
