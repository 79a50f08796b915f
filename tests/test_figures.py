"""The run's figures: one time axis (from the task's start), legends that name each curve
once, and the parameter estimates drawn against the plant's true parameters."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.analysis import plots
from adaptive_interaction.reference.optimal_exciting import fourier_trajectory
from adaptive_interaction.scenarios.excitation_cache import load_record


@pytest.fixture(scope="module")
def two_phase():
    """``paper-adaptive`` cut to 1 s of its optimal motion and 0.5 s of task: π̂ adapts,
    is fitted (or refused, on so short a motion) and the monitor runs."""
    record = load_record("paper-adaptive")
    free = fourier_trajectory(
        record["posture"], record["sine"], record["cosine"], record["base_frequency"], 1.0
    )
    scenario = ai.scenarios.get("paper-adaptive").replace(free_motion=free, task_duration=0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a 1 s motion identifies little: warned, not tested
        return scenario, ai.simulate(scenario)


def test_every_figure_counts_time_from_the_task_start(two_phase):
    scenario, log = two_phase
    for make in (*plots.FIGURES.values(), plots.excitation_figure, plots.parameters_figure):
        figure = make(log, scenario)
        bottom = figure.axes[
            len(figure.axes) - 1 if make is not plots.FIGURES["fig4_joint_errors"] else 0
        ]
        assert bottom.get_xlabel() == "time from task start [s]", make.__name__
        # The free phase lies before 0: its first sample at minus the free duration.
        first = min(
            float(np.min(line.get_xdata())) for line in bottom.lines if len(line.get_xdata()) > 2
        )
        assert first == pytest.approx(-scenario.free_duration, abs=1e-9) or first >= 0.0
        plots.plt.close(figure)


def test_the_excitation_legend_names_each_curve_once(two_phase):
    scenario, log = two_phase
    figure = plots.excitation_figure(log, scenario)
    top, bottom = figure.axes[:2]
    labels = [text.get_text() for text in top.get_legend().get_texts()]
    assert len(set(labels)) == len(labels) == 4
    assert any("(12)" in label and "smallest" in label for label in labels)
    assert any("(18)" in label and "smallest" in label for label in labels)
    # The bottom panel's two ranks: Y_a's (parameters and wrench) and the wrench's alone.
    ranks = {line.get_label(): line.get_ydata() for line in bottom.lines}
    wrench = ranks["(18): wrench components"]
    assert np.nanmax(wrench) == len(scenario.robot.wrench)
    assert np.nanmax(ranks["(12): parameters + wrench"]) > np.nanmax(wrench)
    plots.plt.close(figure)


def test_the_parameter_figure_draws_the_plant_s_truth(two_phase, tmp_path):
    scenario, log = two_phase
    figure = plots.parameters_figure(log, scenario)
    masses = figure.axes[0]
    truth = ai.Regressor(scenario.robot).parameters_of(scenario.plant_model.model)
    estimates = [line for line in masses.lines if len(line.get_xdata()) > 2]
    truths = [line for line in masses.lines if len(line.get_xdata()) == 2]
    assert len(estimates) == len(truths) == scenario.robot.nv
    for b, (estimate, true) in enumerate(zip(estimates, truths, strict=True)):
        np.testing.assert_array_equal(estimate.get_ydata(), log.theta_hat[:, 10 * b])
        assert true.get_ydata()[0] == truth[10 * b]
        assert estimate.get_color() == true.get_color()
    # The payload the controller does not know is the plant's: the tip body's true mass
    # is the URDF's plus it.
    urdf = ai.Regressor(scenario.robot).true_parameters()
    assert truth[10 * (scenario.robot.nv - 1)] > urdf[10 * (scenario.robot.nv - 1)]
    plots.plt.close(figure)
    assert tmp_path / "parameters.png" in plots.save_figures(log, scenario, tmp_path)


def test_no_parameter_figure_when_the_parameters_never_move(tmp_path):
    scenario = ai.scenarios.get("paper").replace(task_duration=0.3, excitation_window=0.2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        paths = plots.save_figures(ai.simulate(scenario), scenario, tmp_path)
    assert tmp_path / "parameters.png" not in paths
    assert tmp_path / "excitation.png" in paths


def test_fig2_fits_the_forces_and_says_where_a_band_is_cut():
    """The paper arm's drives' bound is ±tens of newtons about a 0.8 N set point: the axis
    fits the forces (not the band, which flattened the curves into a line) and the band's
    label gives its width."""
    scenario = ai.scenarios.get("paper").replace(task_duration=1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ai.errors.InfeasibleForce)
        log = ai.simulate(scenario)
    figure = plots.normal_force_figure(log, scenario)
    low, high = figure.axes[0].get_ylim()
    forces = [line.get_ydata() for line in figure.axes[0].lines[:2]]
    span = max(float(np.max(f)) for f in forces) - min(0.0, *(float(np.min(f)) for f in forces))
    assert high - low < 1.5 * max(span, scenario.task.desired_force)  # not the ±40 N band
    labels = figure.axes[0].get_legend_handles_labels()[1]
    assert any(
        label.startswith("model and drives bound (3σ) (±") and "cut by the axes" in label
        for label in labels
    ), labels
    plots.plt.close(figure)
