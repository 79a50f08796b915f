"""Massless links (no ``<inertial>``) in the log-Cholesky map, the physical check and the
log-Cholesky law (without care both refuse such an arm, "l2: mass 0 kg is not > 0").

The arm: a planar 3R whose middle link has no ``<inertial>`` (its joints 0.05 m apart, as
in a compact wrist). A massless body has no log-Cholesky coordinates (its pseudo-inertia
is zero, not positive definite), so the map holds it at exactly zero. Exact zeros and
exact equalities are the right tolerance where the map writes zeros; the round trip is
held to 1e-15 (float64 rounding through the Cholesky factor and the exponentials).
"""

from __future__ import annotations

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.dynamics.log_cholesky import LogCholeskyMap
from adaptive_interaction.dynamics.physical import NonPhysicalParameters, massless_bodies

from .must_shows import assert_identification_must_shows
from .small_arms import planar_3r
from .step_inputs import step_inputs


@pytest.fixture(scope="module")
def regressor(tmp_path_factory) -> ai.Regressor:
    path = tmp_path_factory.mktemp("arm") / "planar3r.urdf"
    path.write_text(planar_3r(middle_mass=None))
    return ai.Regressor(ai.load_robot(path))


def test_the_urdf_parameters_are_physical_with_the_massless_link(regressor):
    assert massless_bodies(regressor) == (1,)
    assert ai.dynamics.physical_violations(regressor, regressor.true_parameters()) == []
    # A zero block is physical only where the model itself has no mass.
    pi = regressor.true_parameters()
    pi[:10] = 0.0
    assert ai.dynamics.physical_violations(regressor, pi) == ["l1: mass 0 kg is not > 0"]


def test_the_map_holds_the_massless_body_at_zero_for_every_theta(regressor):
    chart = LogCholeskyMap(regressor)
    pi = regressor.true_parameters()
    theta = chart.to_coordinates(pi)
    np.testing.assert_allclose(chart.to_parameters(theta), pi, rtol=0, atol=1e-15)
    rng = np.random.default_rng(0)
    held = slice(10, 20)
    for _ in range(5):
        moved = theta + rng.normal(scale=0.5, size=theta.size)
        parameters = chart.to_parameters(moved)
        np.testing.assert_array_equal(parameters[held], 0.0)
        assert ai.dynamics.physical_violations(regressor, parameters) == []
        gradient = rng.normal(size=theta.size)
        pullback = chart.pullback(moved, gradient)
        np.testing.assert_array_equal(pullback[held], 0.0)
        blocks, _ = chart.jacobian_blocks(moved)
        np.testing.assert_array_equal(blocks[1], 0.0)
        # The pullback is the Jacobian's transpose applied to g, the zero block included.
        np.testing.assert_allclose(
            pullback, chart.jacobian(moved).T @ gradient, rtol=1e-12, atol=1e-14
        )
        # The fused step evaluates the same products in another order: a few ulps apart,
        # and the held block exactly zero in both.
        together, pulled = np.empty(chart.n_params), np.empty(chart.n_params)
        chart.write_step(moved, gradient, together, pulled)
        np.testing.assert_allclose(together, parameters, rtol=1e-14, atol=1e-16)
        np.testing.assert_allclose(pulled, pullback, rtol=1e-14, atol=1e-16)
        np.testing.assert_array_equal(together[held], 0.0)
        np.testing.assert_array_equal(pulled[held], 0.0)


def test_the_map_refuses_mass_on_the_massless_body_by_name(regressor):
    chart = LogCholeskyMap(regressor)
    pi = regressor.true_parameters()
    pi[10] = 0.01  # 10 g on l2
    with pytest.raises(NonPhysicalParameters, match="no mass on l2, which the map holds at zero"):
        chart.to_coordinates(pi)


def test_the_log_cholesky_law_adapts_the_others_and_keeps_the_massless_body_at_zero(regressor):
    """Free steps of law (8) in log-Cholesky coordinates: π̂ moves (the other bodies adapt),
    the massless body stays exactly zero, and π̂ stays physical at every step."""
    ctrl = ai.AdaptiveInteractionController(regressor, parametrization="log-cholesky")
    start = ctrl.theta_hat.copy()
    for k in range(200):
        q, dq, q_d, dq_d, ddq_d = step_inputs(regressor.robot.nv, seed=k)
        ctrl.step(q, dq, q_d, dq_d, ddq_d, 1e-3)
        np.testing.assert_array_equal(ctrl.theta_hat[10:20], 0.0)
        assert ai.dynamics.physical_violations(regressor, ctrl.theta_hat) == []
    assert np.abs(ctrl.theta_hat - start).max() > 0.0


@pytest.mark.slow
def test_identification_first_on_an_arm_with_a_massless_link(regressor, tmp_path):
    """``identification_first`` on ``arm_task`` of that arm with an unknown 0.1 kg payload
    (accepted: the log-Cholesky law holds the massless body at zero). Measured:
    held-out torque error 1.2e6× smaller, force 1.1e-6 and estimate 9.5e-7 of h_d (the plant
    on RK4), the massless body exactly zero at every logged step. Bounds: the
    identification targets (tests/must_shows.py)."""
    from pathlib import Path

    from adaptive_interaction.analysis.metrics import all_metrics

    task = ai.scenarios.arm_task(regressor.robot)
    scenario = ai.scenarios.identification_first(task, payload=0.1, payload_center=(0, 0, 0.02))
    log = ai.simulate(scenario)
    m = all_metrics(log, scenario)
    assert_identification_must_shows(m)
    np.testing.assert_array_equal(log.theta_hat[:, 10:20], 0.0)
    # docs/your-arm.md quotes this run.
    text = (Path(__file__).resolve().parents[1] / "docs" / "your-arm.md").read_text()
    assert "1.2e6 times smaller and the force within\n1.1e-6 of the set point" in text
    assert f"{m['torque_error_reduction']:.1e}".startswith("1.2e+06")
    assert f"{m['final_force_error']:.1e}" == "1.1e-06"


@pytest.mark.slow
def test_the_task_on_mujoco_matches_the_built_in_plant(regressor):
    """The arm on MuJoCo (a placeholder mass to compile, the model's zero written back):
    the paper's must-shows hold on both plants (force and estimate within 1 % of h_d).
    Measured: 9.48e-7 of h_d on both."""
    from adaptive_interaction.analysis.metrics import all_metrics

    task = ai.scenarios.arm_task(regressor.robot)
    for plant in ("pinocchio", "mujoco"):
        scenario = task.replace(plant=plant)
        m = all_metrics(ai.simulate(scenario), scenario)
        assert m["final_force_error"] < 0.01 and m["final_estimate_error"] < 0.01, plant
