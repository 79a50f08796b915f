"""Unknown and curved surfaces, end to end: the three scenarios on both plants.

Targets, over the last second: the force along the true local normal
within 2 % of ``h_d``, ``∠(n̂, n)`` at most 2°, the tangential path error (defined in
:mod:`adaptive_interaction.analysis.surface_metrics`) at most 1 mm. Measured (both plants)
they are far inside: below 0.02 %, 0.011° and 0.021 mm; the targets are the task's and
are not tightened to the measurement. The geometric checks of the metrics are closed-form
(round-off).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.analysis.metrics import all_metrics
from adaptive_interaction.analysis.plots import save_figures
from adaptive_interaction.analysis.surface_metrics import (
    normal_angle_error,
    tangential_path_error,
)

SCENARIOS = ("paper-unknown-slope", "panda-unknown-table", "panda-sphere")
PLANTS = ("pinocchio", "mujoco")


@pytest.fixture(scope="module")
def runs() -> dict[tuple[str, str], tuple[ai.Scenario, ai.Log]]:
    return {}


def _run(
    runs: dict[tuple[str, str], tuple[ai.Scenario, ai.Log]], name: str, plant: str
) -> tuple[ai.Scenario, ai.Log]:
    if (name, plant) not in runs:
        if plant == "mujoco":
            pytest.importorskip("mujoco")
        scenario = ai.scenarios.get(name).replace(plant=plant)
        runs[name, plant] = (scenario, ai.simulate(scenario))
    return runs[name, plant]


@pytest.mark.parametrize("name", SCENARIOS)
def test_the_controller_is_not_told_the_normal(name: str) -> None:
    """A vertical prior, off the true normal at the path start by the stated tilt."""
    scenario = ai.scenarios.get(name)
    estimation = scenario.task.normal_estimation
    assert estimation is not None
    np.testing.assert_array_equal(estimation.prior, [0.0, 0.0, -1.0])
    true = scenario.task.contact.normal_at(scenario.task.path.start)
    tilt = math.degrees(math.acos(float(true @ estimation.prior)))
    expected = {"paper-unknown-slope": 15.0, "panda-unknown-table": 10.0}.get(name)
    if expected is None:  # the sphere: the start is 7.5 cm from the top, R = 0.3 m
        expected = math.degrees(math.atan2(0.075, 0.303))
    assert tilt == pytest.approx(expected, abs=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.parametrize("name", SCENARIOS)
def test_follows_the_unknown_surface(runs, name: str, plant: str) -> None:
    scenario, log = _run(runs, name, plant)
    metrics = all_metrics(log, scenario)
    assert metrics["final_surface_force_error"] <= 0.02
    assert metrics["final_normal_angle_error_deg"] <= 2.0
    assert metrics["final_tangential_path_error"] <= 1e-3
    assert log.n_hat.shape == (len(log.t), 3)


def _frictional(name: str, plant: str, hold: bool) -> tuple[ai.Scenario, ai.Log]:
    base = ai.scenarios.get(name)
    estimation = dataclasses.replace(base.task.normal_estimation, hold_without_motion=hold)
    scenario = base.replace(plant=plant, surface_friction=FRICTION, normal_estimation=estimation)
    return scenario, ai.simulate(scenario)


#: Coulomb coefficient of the frictional variants (a cone of half-angle 16.7°).
FRICTION = 0.3


@pytest.mark.slow
@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.parametrize("name", ["panda-unknown-table", "panda-sphere"])
def test_friction_updates_only_while_sliding(name: str, plant: str) -> None:
    """With μ = 0.3 and ``hold_without_motion`` the friction along the measured velocity
    is removed while the tip slides and the estimate is held at rest: the targets above
    hold (measured: 0.6 %, 1.2°, 0.22 mm at worst)."""
    if plant == "mujoco":
        pytest.importorskip("mujoco")
    scenario, log = _frictional(name, plant, hold=True)
    metrics = all_metrics(log, scenario)
    assert metrics["final_surface_force_error"] <= 0.02
    assert metrics["final_normal_angle_error_deg"] <= 2.0
    assert metrics["final_tangential_path_error"] <= 1e-3


@pytest.mark.slow
def test_friction_at_rest_biases_the_estimate_within_the_cone() -> None:
    """The documented failure mode: updated at rest, the estimate follows the static
    friction force, anywhere in the cone (measured 3.8°: more than the 2° target, never
    more than ``atan μ``)."""
    scenario, log = _frictional("panda-unknown-table", "pinocchio", hold=False)
    angle = all_metrics(log, scenario)["final_normal_angle_error"]
    assert 2.0 < math.degrees(angle) <= math.degrees(math.atan(FRICTION))


@pytest.mark.slow
def test_the_angle_figure_is_written(runs, tmp_path) -> None:
    scenario, log = _run(runs, "panda-sphere", "pinocchio")
    paths = save_figures(log, scenario, tmp_path)
    assert tmp_path / "normal_angle_error.png" in paths


@pytest.mark.slow
def test_fig5_plots_the_depth_below_the_curved_surface(runs) -> None:
    """On the sphere Fig. 5's depth is the sphere's own penetration, the number
    ``final_penetration`` reports (the plane through the apex would put the tip about
    10 mm deep at the arc's ends, where it is 1 mm in)."""
    from adaptive_interaction.analysis.plots import trajectory_figure

    scenario, log = _run(runs, "panda-sphere", "pinocchio")
    figure = trajectory_figure(log, scenario)
    plotted = figure.axes[0].lines[0].get_ydata()  # the tip's depth [mm], over the task
    task = log.t - scenario.free_duration >= 0
    sphere = 1e3 * np.array([scenario.task.contact.penetration(x) for x in log.x[task]])
    np.testing.assert_allclose(plotted, sphere, rtol=0, atol=1e-12)
    final = log.t >= log.t[-1] - scenario.task.window + 0.5 * scenario.dt
    penetration = all_metrics(log, scenario)["final_penetration"]
    assert np.mean(plotted[final[task]]) == pytest.approx(1e3 * penetration, rel=1e-9)
    plane = 1e3 * (log.x[task] - scenario.task.contact.point) @ scenario.task.contact.normal
    assert np.max(np.abs(plane - sphere)) > 5.0  # the plane's depth was this far off


@pytest.mark.slow
def test_a_surface_never_touched_keeps_the_prior() -> None:
    """The documented fallback: the slope moved 10 cm deeper (it rises 5.4 cm along the
    path; the shift is bounded at 2 cm) is never touched; ``n̂`` stays the prior all run
    (free-space transients of ``ĥ`` stay below the gate), the force error is 100 %."""
    base = ai.scenarios.get("paper-unknown-slope")
    away = base.task.contact.translated(0.1 * base.task.contact.normal)
    scenario = base.replace(contact=away)
    log = ai.simulate(scenario)
    assert np.all(log.h == 0.0)
    np.testing.assert_array_equal(log.n_hat, np.tile([0.0, 0.0, -1.0], (len(log.t), 1)))
    metrics = all_metrics(log, scenario)
    assert metrics["final_surface_force_error"] == 1.0
    assert math.isnan(metrics["task_normal_angle_error"])


def test_known_normal_is_logged() -> None:
    """Without an estimate ``log.n_hat`` is the normal the scenario gives."""
    scenario = ai.scenarios.get("paper").replace(task_duration=0.05)
    log = ai.simulate(scenario)
    np.testing.assert_array_equal(log.n_hat, np.tile(scenario.task.contact.normal, (len(log.t), 1)))


# --------------------------------------------------------------- the metrics' geometry
def test_tangential_path_error_on_a_sphere() -> None:
    """A tip on the path's projection, pressed 1 mm in, has no tangential error; moved
    1 mm along the surface, it has 1 mm."""
    sphere = ai.simulation.ContactSphere((0.0, 0.0, 0.0), 0.3, 5000.0)
    path = np.array([[0.1, 0.05, 0.3], [0.0, 0.0, 0.4]])
    normals = np.array([sphere.normal_at(p) for p in path])
    on_surface = -0.3 * normals  # the nearest points (the centre is the origin)
    pressed = on_surface + 1e-3 * normals
    np.testing.assert_allclose(tangential_path_error(sphere, pressed, path), 0.0, atol=1e-15)
    tangent = np.cross(normals, [0.0, 1.0, 0.0])
    tangent /= np.linalg.norm(tangent, axis=1)[:, None]
    moved = on_surface + 1e-3 * tangent
    np.testing.assert_allclose(tangential_path_error(sphere, moved, path), 1e-3, rtol=1e-9)
    angles = normal_angle_error(sphere, pressed, -normals)
    np.testing.assert_allclose(angles, math.pi, rtol=1e-12)


def test_a_prior_pointing_out_of_the_surface_is_refused() -> None:
    """The other usual convention (the normal out of the surface) made the force loop push
    the wrong way, 36× the set point, with no error; it is refused naming the argument."""
    import dataclasses

    scenario = ai.scenarios.get("paper-unknown-slope")
    flipped = dataclasses.replace(scenario.task.normal_estimation, prior=np.array([0.0, 0.0, 1.0]))
    with pytest.raises(ai.InvalidArgument, match="normal_estimation.prior: expected a direction"):
        scenario.replace(normal_estimation=flipped)


@pytest.mark.slow
def test_the_contact_metrics_of_a_curved_surface_use_its_local_normal(runs) -> None:
    """On the sphere the metrics take the true surface's normal at the tip, not the apex
    normal (with which ``final_force_error`` reads 2.9 % and ``penetration_error`` 876 %
    while the force along the local normal holds to 2e-5), so the two agree (to the
    rounding of one projection) and the penetration is the sphere's own."""
    from adaptive_interaction.analysis.metrics import all_metrics

    scenario, log = _run(runs, "panda-sphere", "pinocchio")
    metrics = all_metrics(log, scenario)
    assert metrics["final_force_error"] == pytest.approx(
        metrics["final_surface_force_error"], abs=1e-9
    )
    assert metrics["penetration_error"] < 0.02
