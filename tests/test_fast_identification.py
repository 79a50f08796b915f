"""The registered two-phase scenarios: identified in 15 s, then the contact task."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.analysis.identification import offline_identification
from adaptive_interaction.analysis.metrics import all_metrics
from adaptive_interaction.scenarios.excitation_cache import CACHED_SCENARIOS

from .must_shows import assert_identification_must_shows
from .small_arms import LIGHT_3R


def test_batch_fit_is_a_flag() -> None:
    with pytest.raises(ai.errors.InvalidArgument, match="batch_fit"):
        ai.scenarios.get("paper-adaptive").replace(batch_fit=1)


@pytest.mark.parametrize("name", list(CACHED_SCENARIOS))
def test_fast_scenarios_use_the_cached_motion_and_the_physical_law(name: str) -> None:
    scenario = ai.scenarios.get(name)
    assert scenario.identification.free_motion.duration <= 15.0
    assert (
        scenario.estimation.parametrization == "log-cholesky" and scenario.identification.batch_fit
    )


@pytest.fixture(scope="module", params=list(CACHED_SCENARIOS))
def fast_run(request):
    scenario = ai.scenarios.get(request.param)
    log = ai.simulate(scenario)
    return scenario, log, all_metrics(log, scenario)


@pytest.mark.slow
def test_identified_in_15_s_then_the_contact_task_holds(fast_run) -> None:
    """Measured (docs/estimation.md): held-out torque error 239-7313x below the URDF's,
    final force and estimate within 0.6 % of h_d, joint error <= 1.8e-5 rad, tangential
    estimate <= 0.013 N. The bounds are the targets; test_pinned_identification.py pins
    the paper arm's run closer."""
    scenario, log, m = fast_run
    assert m["free_phase_contact_force"] == 0.0 and m["joint_limit_violation"] == 0.0
    assert m["torque_error_reduction"] >= 20.0
    assert m["final_force_error"] < 0.01 and m["final_estimate_error"] < 0.01
    assert m["final_joint_error"] < 1e-3
    assert m["final_tangential_estimate"] < 0.05
    regressor = ai.Regressor(scenario.robot)
    # Physical at every logged step (log-Cholesky law, then the physical fit).
    for row in log.theta_hat[:: max(1, len(log.t) // 200)]:
        assert ai.dynamics.physical_violations(regressor, row) == []
    _, numbers = offline_identification(log, scenario)
    assert numbers["offline_reduction"] >= 20.0
    assert np.isfinite(numbers["online_torque_error"])


@pytest.mark.slow
def test_the_motion_excites_every_identifiable_combination(fast_run) -> None:
    """The excitation monitor as the 15 s motion ends: every base parameter and every
    estimated wrench component (paper arm 9 + 2, Panda 50 + 3)."""
    scenario, log, m = fast_run
    end = round(scenario.identification.free_motion.duration / scenario.dt) - 1
    n_base = ai.dynamics.BaseParameters.of(ai.Regressor(scenario.robot)).n_base
    n_wrench = len(ai.simulation.build_controller(scenario).wrench_indices)
    assert log.excitation[end, 0] == n_base + n_wrench
    # What excitation.png's two ranks show and metrics.json counts: the parameters alone
    # (along the reference) and the wrench components beside them.
    assert log.wrench_excitation[end, 0] == n_wrench
    assert m["excited_combinations"] == n_base


def _rounds_to(measured: float, quoted: str) -> bool:
    """``measured`` rounds to ``quoted`` (``"695"``, ``"0.004"``, ``"2.1e-6"``, ``"2.2e5"``)
    at the quoted number's last digit: within half a unit of it."""
    mantissa, _, exponent = quoted.partition("e")
    decimals = len(mantissa.partition(".")[2])
    unit = 10.0 ** (int(exponent or 0) - decimals)
    return abs(measured - float(quoted)) <= 0.5 * unit * (1 + 1e-9)


@pytest.mark.slow
def test_the_numbers_docs_estimation_quotes(fast_run) -> None:
    """The row of docs/estimation.md's 15 s table: online and offline held-out reductions,
    true force and estimate vs h_d, joint error and tangential estimate, as measured."""
    scenario, log, m = fast_run
    text = (Path(__file__).resolve().parents[1] / "docs" / "estimation.md").read_text()
    rows = [line for line in text.splitlines() if line.startswith(f"| {scenario.name} | ")]
    row = next(line for line in rows if line.count("×") == 2 and line.count("%") == 2)
    cells = [cell.strip() for cell in row.strip("|").split("|")][1:]
    _, numbers = offline_identification(log, scenario)
    measured = [
        numbers["online_reduction"],
        numbers["offline_reduction"],
        100 * m["final_force_error"],
        100 * m["final_estimate_error"],
        m["final_joint_error"],
        m["final_tangential_estimate"],
    ]
    for cell, value in zip(cells, measured, strict=True):
        assert _rounds_to(value, cell.split()[0].rstrip("×")), (scenario.name, cell, value)


def test_identification_first_checks_its_task() -> None:
    task = ai.scenarios.get("paper")
    with pytest.raises(ai.errors.InvalidArgument, match="task"):
        ai.scenarios.identification_first("paper")
    with pytest.raises(ai.errors.InvalidArgument, match="payload"):
        ai.scenarios.identification_first(task, payload=-1.0)
    with pytest.raises(ai.errors.InvalidArgument, match="motion"):
        ai.scenarios.identification_first(task, motion=np.zeros(3))
    sphere = ai.scenarios.get("panda-sphere")
    with pytest.raises(ai.errors.InvalidArgument, match="task.contact"):
        ai.scenarios.identification_first(sphere)


@pytest.mark.slow
def test_identification_first_on_a_users_light_arm(tmp_path) -> None:
    """A documented way to identify one's own arm: ``identification_first``
    on ``arm_task`` of a light 3R (0.6 kg of links) with an unknown 0.1 kg payload: the
    motion designed for it, then the task (the plant on RK4). Measured: held-out torque
    error 2.4e5× smaller, force within 1.5e-6 of h_d and estimate within 7e-7, joint error
    3e-9 rad. Bounds: the identification targets (tests/must_shows.py)."""
    (tmp_path / "light3.urdf").write_text(LIGHT_3R)
    task = ai.scenarios.arm_task(ai.load_robot(tmp_path / "light3.urdf"))
    scenario = ai.scenarios.identification_first(task, payload=0.1, payload_center=(0, 0, 0.02))
    assert (
        scenario.identification.free_motion.duration == 15.0 and scenario.identification.batch_fit
    )
    assert scenario.plant_model.model.inertias[-1].mass > task.robot.model.inertias[-1].mass
    log = ai.simulate(scenario)
    m = all_metrics(log, scenario)
    assert_identification_must_shows(m)
    # docs/your-arm.md quotes this run: "2.4e5 times smaller", "1.5e-6", "7e-7".
    text = (Path(__file__).resolve().parents[1] / "docs" / "your-arm.md").read_text()
    assert "came out 2.4e5 times smaller" in text and "within\n1.5e-6 of the set point" in text
    assert "its estimate within 7e-7" in text
    assert _rounds_to(m["torque_error_reduction"], "2.4e5")
    assert _rounds_to(m["final_force_error"], "1.5e-6")
    assert _rounds_to(m["final_estimate_error"], "7e-7")
    again = ai.scenarios.identification_first(
        task, payload=0.1, motion=scenario.identification.free_motion
    )
    assert (
        again.identification.free_motion is scenario.identification.free_motion
    )  # reused, not designed again
    _, cached = ai.scenarios.fast_identification.first_motion(task)
    assert cached  # the design was kept: the next call reads it
