"""Physically consistent adaptation (log-Cholesky) against the Euclidean law (8)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.analysis.metrics import contact_metrics
from adaptive_interaction.dynamics.physical import (
    _pseudo_inertias,
    nonnegative_indices,
    physical_margin,
)
from adaptive_interaction.errors import InvalidArgument
from adaptive_interaction.scenarios.paper import paper_identification_random

#: Single steps with gains chosen for the equations, not for the arm's inertia (the
#: warning is for closed loops: tests/test_gain_changes.py).
pytestmark = pytest.mark.filterwarnings("ignore::adaptive_interaction.errors.DivergingDamping")


def _invalid_rows(scenario: ai.simulation.Scenario, log: ai.simulation.Log) -> int:
    """Logged steps whose ``π̂`` is not a physical set of rigid bodies (a pseudo-inertia not
    positive definite) or has a negative friction / rotor inertia; every logged step, the
    pseudo-inertias' eigenvalues in one batch."""
    regressor = ai.Regressor(scenario.robot)
    joint = nonnegative_indices(regressor)
    theta = log.theta_hat
    blocks = theta[:, : regressor.n_inertial].reshape(-1, 10)
    smallest = np.linalg.eigvalsh(_pseudo_inertias(blocks))[:, 0].reshape(len(theta), -1)
    # The batch agrees with the per-body function on the first row.
    np.testing.assert_allclose(smallest[0], physical_margin(regressor, theta[0]), rtol=1e-9)
    invalid = (smallest.min(axis=1) <= 0) | np.any(theta[:, joint] < 0, axis=1)
    return int(np.sum(invalid))


def _short(scenario: ai.simulation.Scenario, duration: float) -> ai.simulation.Scenario:
    free = dataclasses.replace(scenario.identification.free_motion, duration=duration)
    return scenario.replace(free_motion=free, task_duration=0.5)


@pytest.mark.slow
def test_euclidean_law_leaves_the_physical_set_log_cholesky_does_not() -> None:
    """The first 5 s of the random-motion paper identification: law (8) as printed makes the
    estimate non-physical (the URDF's links are thin rods, at the boundary of the set), the
    log-Cholesky law keeps every logged estimate physical."""
    scenario = _short(paper_identification_random(), 5.0)
    euclidean = ai.simulate(scenario)
    consistent_scenario = scenario.replace(parametrization="log-cholesky")
    consistent = ai.simulate(consistent_scenario)
    assert _invalid_rows(scenario, euclidean) > 0.5 * len(euclidean.t)
    assert _invalid_rows(consistent_scenario, consistent) == 0


@pytest.mark.slow
def test_log_cholesky_identifies_the_payload_as_well() -> None:
    """The whole 120 s random-motion identification with the consistent law (no fit at the
    end): physical at every logged step, and the final force estimate within the scenario's
    2 % target, like the Euclidean law."""
    scenario = paper_identification_random().replace(parametrization="log-cholesky")
    log = ai.simulate(scenario)
    assert _invalid_rows(scenario, log) == 0
    metrics = contact_metrics(log, scenario)
    assert metrics["final_estimate_error"] < 0.02
    assert metrics["final_force_error"] < 0.02


def test_log_cholesky_controller_rejects_what_it_cannot_represent() -> None:
    robot = ai.load_robot("paper_2dof")
    regressor = ai.Regressor(robot)
    theta = regressor.true_parameters()
    theta[0] = -1.0  # a negative mass
    with pytest.raises(InvalidArgument, match="link1"):
        ai.AdaptiveInteractionController(
            regressor, initial_parameters=theta, parametrization="log-cholesky"
        )
    with pytest.raises(InvalidArgument, match="parametrization"):
        ai.AdaptiveInteractionController(regressor, parametrization="cholesky")
    with pytest.raises(InvalidArgument, match="parametrization"):
        ai.AdaptiveInteractionController(
            ai.Regressor(robot, base=True), parametrization="log-cholesky"
        )
    ctrl = ai.AdaptiveInteractionController(regressor, parametrization="log-cholesky")
    with pytest.raises(InvalidArgument):
        ctrl.theta_hat = theta


def test_log_cholesky_step_is_a_gradient_step() -> None:
    """To first order a log-Cholesky step is ``Δπ ≈ dt J K_θ⁻¹ Jᵀ Yᵀ σ`` with ``J K_θ⁻¹ Jᵀ``
    positive semi-definite: it always has a non-negative inner product with the Euclidean
    law's direction ``Yᵀ σ`` (it lowers the parameter-error term of the Lyapunov function,
    as law (8) does). Checked on 20 random states of the Panda; K_π = 1e4 keeps the step
    small, so that the first-order term dominates."""
    regressor = ai.Regressor(ai.load_robot("panda"))
    rng = np.random.default_rng(1)
    lam = 10.0
    for _ in range(20):
        ctrl = ai.AdaptiveInteractionController(
            regressor, gains=ai.Gains(k_pi=1e4), parametrization="log-cholesky"
        )
        q = rng.uniform(-1, 1, 7)
        dq, q_d, dq_d, ddq_d = rng.normal(size=7), q + 0.01, rng.normal(size=7), rng.normal(size=7)
        start = ctrl.theta_hat
        ctrl.step(q, dq, q_d, dq_d, ddq_d, 1e-3)
        sigma = dq_d - dq + lam * (q_d - q)
        Y = regressor(q, dq, dq_d + lam * (q_d - q), ddq_d + lam * (dq_d - dq))
        direction = Y.T @ sigma
        step = ctrl.theta_hat - start
        assert direction @ step > 0.0
