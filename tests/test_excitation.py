"""The online excitation monitor (eqs. 12 and 18) and the insufficient-excitation warning."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.errors import InsufficientExcitation, InvalidArgument
from adaptive_interaction.estimation.excitation import Excitation, ExcitationMonitor
from adaptive_interaction.scenarios.paper import paper_identification_random


def test_window_integral_of_a_constant_regressor() -> None:
    """For a constant ``Y_a`` the windowed integral is ``Y_aᵀ Y_a Σ_k dt e^{−k dt/T}``: the
    geometric sum, to rounding."""
    rng = np.random.default_rng(0)
    Y_aT = rng.normal(size=(5, 3))
    JS = rng.normal(size=(2, 3))
    monitor = ExcitationMonitor(5, 2, window=0.5, every=1)
    dt, steps = 1e-3, 300
    for _ in range(steps):
        monitor.update(Y_aT, JS, dt)
    decay = math.exp(-dt / 0.5)
    weight = dt * (1 - decay**steps) / (1 - decay)
    np.testing.assert_allclose(monitor.information, weight * Y_aT @ Y_aT.T, rtol=1e-12)
    np.testing.assert_allclose(monitor.wrench_information, weight * JS @ JS.T, rtol=1e-12)
    # A rank-3 regressor excites 3 of the 5 columns' combinations.
    assert monitor.regressor is not None and monitor.regressor.rank == 3
    assert monitor.wrench is not None and monitor.wrench.rank == 2


def test_report_is_unit_free() -> None:
    """Scaling a column (a change of units of a parameter) does not change the report."""
    rng = np.random.default_rng(1)
    A = rng.normal(size=(40, 4))
    M = A.T @ A
    D = np.diag([1e-2, 1.0, 1e2, 7.0])
    a, b = Excitation.of(M), Excitation.of(D @ M @ D)
    assert a.rank == b.rank == 4
    np.testing.assert_allclose([a.smallest, a.condition], [b.smallest, b.condition], rtol=1e-8)


@pytest.mark.slow
def test_monitor_in_a_simulation_and_the_warning() -> None:
    """A 3 s exciting motion excites everything identifiable on the paper arm (no warning);
    holding the arm still excites only the gravity combinations, and the run warns."""
    base = paper_identification_random()
    short = dataclasses.replace(base.identification.free_motion, duration=3.0)
    scenario = base.replace(free_motion=short, task_duration=0.2, excitation_window=3.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", InsufficientExcitation)
        log = ai.simulate(scenario)
    assert np.all(np.isfinite(log.excitation)) and np.all(np.isfinite(log.wrench_excitation))
    free = log.t < short.duration
    assert np.max(log.excitation[free, 0]) == 11  # 9 base parameters + 2 wrench components
    still = dataclasses.replace(short, amplitudes=np.zeros_like(short.amplitudes))
    with pytest.warns(InsufficientExcitation, match="identifiable combinations"):
        ai.simulate(scenario.replace(free_motion=still))


def test_bad_monitor_arguments() -> None:
    with pytest.raises(InvalidArgument, match="window"):
        ExcitationMonitor(3, 2, window=0.0)
    with pytest.raises(InvalidArgument, match="every"):
        ExcitationMonitor(3, 2, window=1.0, every=0)
    with pytest.raises(InvalidArgument, match="excitation_window"):
        ai.scenarios.get("paper").replace(excitation_window=-1.0)


def test_excitation_figure_is_written(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from adaptive_interaction.analysis.plots import save_figures

    scenario = ai.scenarios.get("paper").replace(task_duration=0.3, excitation_window=0.2)
    paths = save_figures(ai.simulate(scenario), scenario, tmp_path)
    assert (tmp_path / "excitation.png") in paths and (tmp_path / "excitation.png").stat().st_size


def test_non_finite_input_is_reported_not_absorbed() -> None:
    """A NaN in the regressor would poison the window for good: the report raises."""
    monitor = ExcitationMonitor(2, 1, window=1.0, every=1)
    with pytest.raises(ai.NonFiniteValue, match="information"):
        monitor.update(np.array([[np.nan, 0.0], [1.0, 0.0]]), np.ones((1, 2)), 1e-3)
    with pytest.raises(InvalidArgument, match="information"):
        Excitation.of(np.ones(3))


def test_reset_empties_the_window() -> None:
    """After :meth:`reset` the monitor is as new: no information, no report, and the next
    steps integrate from zero (the same values as a fresh monitor's)."""
    rng = np.random.default_rng(2)
    Y_aT, JS = rng.normal(size=(5, 3)), rng.normal(size=(2, 3))
    monitor, fresh = ExcitationMonitor(5, 2, 0.5, every=1), ExcitationMonitor(5, 2, 0.5, every=1)
    for _ in range(30):
        monitor.update(Y_aT, JS, 1e-3)
    monitor.reset()
    assert monitor.regressor is None and monitor.wrench is None
    np.testing.assert_array_equal(monitor.information, 0.0)
    np.testing.assert_array_equal(monitor.wrench_information, 0.0)
    for _ in range(3):
        monitor.update(Y_aT, JS, 1e-3)
        fresh.update(Y_aT, JS, 1e-3)
    np.testing.assert_array_equal(monitor.information, fresh.information)
    np.testing.assert_array_equal(monitor.wrench_information, fresh.wrench_information)


def test_a_new_window_sets_the_decay() -> None:
    """A window reassigned between steps decays by ``e^{−dt/T}`` at the new ``T``: after
    one step at a 1 ms window an old integral keeps e^{−1} of itself, as a monitor made
    with that window does (a decay cached on ``dt`` alone would give 0.192 either way)."""
    Y_aT, JS = np.ones((2, 1)), np.ones((1, 1))
    monitor = ExcitationMonitor(2, 1, window=0.5, every=1)
    monitor.update(Y_aT, JS, 1e-3)
    before = monitor.information
    monitor.window = 1e-3
    monitor.update(np.zeros((2, 1)), np.zeros((1, 1)), 1e-3)
    np.testing.assert_allclose(monitor.information, math.exp(-1.0) * before, rtol=1e-15)
    with pytest.raises(InvalidArgument, match="window"):
        monitor.window = 0.0
