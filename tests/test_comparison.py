"""The momentum observer beside the adaptive controller, and the estimator comparison."""

from __future__ import annotations

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.analysis.comparison import comparison_table, conditions
from adaptive_interaction.analysis.metrics import estimator_metrics
from adaptive_interaction.errors import InvalidArgument


@pytest.fixture(scope="module")
def paper_run() -> tuple[ai.simulation.Log, ai.simulation.Scenario]:
    scenario = ai.scenarios.get("paper").replace(observer_gain=50.0)
    return ai.simulate(scenario), scenario


def test_observer_recovers_the_force_on_the_exact_model(
    paper_run: tuple[ai.simulation.Log, ai.simulation.Scenario],
) -> None:
    """The target: within 1 % of the true force at steady state (exact model, paper)."""
    log, scenario = paper_run
    metrics = estimator_metrics(log, scenario, "h_observer")
    assert metrics["steady_state_error"] < 0.01
    assert metrics["tangential_error"] < 0.01 * scenario.task.desired_force
    adaptive = estimator_metrics(log, scenario, "h_hat")
    assert adaptive["steady_state_error"] < 0.01
    assert 0.0 <= metrics["settling_time"] < scenario.task.task_duration


def test_without_observer_the_log_says_so() -> None:
    scenario = ai.scenarios.get("paper").replace(task_duration=0.05)
    log = ai.simulate(scenario)
    assert np.all(np.isnan(log.h_observer))
    with pytest.raises(InvalidArgument, match="h_observer"):
        estimator_metrics(log, scenario, "h_observer")
    with pytest.raises(InvalidArgument, match="estimate"):
        estimator_metrics(log, scenario, "h")


def test_unknown_payload_biases_both_estimators_alike() -> None:
    """A payload neither model has is a constant force at the tip to both estimators: both
    steady-state estimates are off by its weight (25 % of h_d), to within 2 % of h_d."""
    scenario = conditions(ai.scenarios.get("paper"))["unknown payload"]
    log = ai.simulate(scenario)
    for estimate in ("h_hat", "h_observer"):
        error = estimator_metrics(log, scenario, estimate)["steady_state_error"]
        assert abs(error - 0.25) < 0.02, estimate


def test_comparison_table_lists_every_condition_and_estimator() -> None:
    fake = {
        "a": {
            "adaptive": {
                "steady_state_error": 0.01,
                "rms_error": 0.1,
                "settling_time": float("nan"),
                "tangential_error": 0.0,
            }
        }
    }
    table = comparison_table(fake)
    assert "| a | adaptive | 1 % | 10 % | never |" in table


@pytest.mark.slow
def test_compare_estimators_runs_every_condition_and_reports_it(tmp_path) -> None:
    """Four runs of the paper: on the exact model both estimates are within 1 % of the
    true force; the unknown payload (25 % of h_d) biases both alike, by about its weight;
    the summary is plain floats, and both figures are written."""
    import json

    from adaptive_interaction.analysis import plots
    from adaptive_interaction.analysis.comparison import (
        compare_estimators,
        save_comparison_figure,
        summary,
    )

    scenario = ai.scenarios.get("paper")
    results, logs = compare_estimators(scenario)
    labels = ("exact model", "unknown payload", "sensor noise", "noise + delay")
    assert tuple(results) == labels and tuple(logs) == labels
    for label in labels:
        assert set(results[label]) == {"adaptive", "momentum observer"}
    exact = results["exact model"]
    assert exact["adaptive"]["steady_state_error"] < 0.01
    assert exact["momentum observer"]["steady_state_error"] < 0.01
    payload = results["unknown payload"]
    for estimator in ("adaptive", "momentum observer"):
        # The weight is 25 % of h_d; a force loop on a biased estimate leaves the bias.
        assert 0.1 < payload[estimator]["steady_state_error"] < 0.5, estimator
    plain = summary(results)
    json.dumps(plain)  # JSON-able: plain floats only (NaN where a run never settled)
    assert all(type(v) is float for by in plain.values() for m in by.values() for v in m.values())
    assert plain["exact model"]["adaptive"] == {k: float(v) for k, v in exact["adaptive"].items()}
    figure = save_comparison_figure(logs, scenario, tmp_path / "estimators.png")
    assert figure.stat().st_size > 10_000
    one = save_comparison_figure(logs, scenario, tmp_path / "one.png", labels=("exact model",))
    assert one.stat().st_size > 5_000
    runs = {label: (logs[label], conditions(scenario)[label]) for label in labels[:2]}
    written = plots.save_comparison(runs, tmp_path / "runs.png")
    assert written == tmp_path / "runs.png" and written.stat().st_size > 10_000
    figure = plots.comparison_figure(runs)
    lines = figure.axes[0].get_lines()
    assert len(lines) == 2 * len(runs) + 1  # true and estimated per run, and the set point
    plt = pytest.importorskip("matplotlib.pyplot")
    plt.close(figure)
