"""The paper's experiment and the identification experiment, end to end (Figs. 2–5).

Targets come from the paper (Figs. 2–5) as DESIGN.md §3 states them in numbers.
"""

from __future__ import annotations

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.analysis.metrics import all_metrics


@pytest.fixture(scope="module")
def paper_run():
    scenario = ai.scenarios.get("paper")
    return scenario, ai.simulate(scenario)


@pytest.fixture(scope="module")
def identification_runs():
    runs = {}
    for name in ("paper-adaptive", "paper-adaptive-law8", "paper-skip-identification"):
        scenario = ai.scenarios.get(name)
        log = ai.simulate(scenario)
        runs[name] = (scenario, log, all_metrics(log, scenario))
    return runs


def test_registry():
    assert ai.scenarios.names()[:2] == ("paper", "paper-adaptive")
    with pytest.raises(ai.ScenarioNotFound, match="known: paper"):
        ai.scenarios.get("nope")


def test_paper_scenario_matches_table_3(paper_run):
    scenario, _ = paper_run
    assert scenario.robot.name == "paper_2dof"
    assert scenario.task.desired_force == 0.8
    assert (
        scenario.task.task_phase == ai.Phase.CONTACT and scenario.identification.free_motion is None
    )
    assert (scenario.gains.k_d, scenario.gains.lam, scenario.gains.k_h) == (10.0, 10.0, 5e-4)
    np.testing.assert_allclose(scenario.task.contact.normal, [0, 0, -1])


def test_paper_figures_2_to_5(paper_run):
    scenario, log = paper_run
    m = all_metrics(log, scenario)
    # Fig. 2: over the last second the true and the estimated normal force are within 1 %
    # of 0.8 N.
    assert m["final_force_error"] < 0.01
    assert m["final_estimate_error"] < 0.01
    # Fig. 3: the tangential estimate vanishes (below 1 % of 0.8 N).
    assert m["final_tangential_estimate"] < 0.008
    # Fig. 4: joint errors vanish once the force is constant.
    assert m["final_joint_error"] < 1e-4
    # Fig. 5: the tip settles at the penetration h_d / k, and the tangential path is the
    # reference's.
    assert m["penetration_error"] < 0.05
    assert m["task_tangential_path_error"] < 1e-4
    # The tip starts off the surface and the force loop brings it into contact.
    assert 0.2 < m["time_to_contact"] < 2.0
    assert log.h[0, 2] == 0.0


def test_paper_run_is_pinned_to_what_the_library_achieves(paper_run):
    """The paper's targets above are 6–125× looser than what the run achieves; these pins
    (a deterministic run, with a 3× margin over what it achieves) fail on a 3× regression."""
    scenario, log = paper_run
    m = all_metrics(log, scenario)
    assert m["final_force_error"] < 0.0047  # measured 0.00155; 3× margin
    assert m["final_estimate_error"] < 0.003  # measured 0.000985; 3× margin
    assert m["final_estimation_error"] < 0.0018  # measured 0.000596; 3× margin
    assert m["final_tangential_estimate"] < 0.0016  # [N] measured 0.000542; 3× margin
    assert m["final_joint_error"] < 5.4e-6  # [rad] measured 1.81e-6; 3× margin
    assert m["penetration_error"] < 0.0011  # measured 0.00036; 3× margin
    assert m["slide_normal_estimation_error"] < 0.055  # measured 0.0183; 3× margin
    assert m["slide_tangential_estimation_error"] < 0.053  # measured 0.0176; 3× margin
    assert m["task_peak_force"] - 1.0 < 0.1  # overshoot: measured 0.033; 3× margin
    assert 0.52 < m["time_to_contact"] < 2.08  # [s] measured 1.04; 2× either way


def test_phase_and_log_shapes(paper_run):
    scenario, log = paper_run
    n = len(log.t)
    assert n == round(scenario.duration * scenario.physics.control_rate)
    assert log.q.shape == (n, 2) and log.h.shape == (n, 6) and log.x.shape == (n, 3)
    assert set(log.phase) == {"contact"}
    np.testing.assert_array_equal(log.h_hat[:, [1, 3, 4, 5]], 0.0)


def test_log_roundtrip(paper_run, tmp_path):
    _, log = paper_run
    path = log.save(tmp_path / "log.npz")
    again = ai.Log.load(path)
    np.testing.assert_array_equal(again.h_hat, log.h_hat)
    np.testing.assert_array_equal(again.phase, log.phase)
    assert again.metadata["scenario"] == "paper"


def test_log_save_without_npz_in_a_new_folder_loads_back_from_either_path(paper_run, tmp_path):
    """NumPy appends ``.npz``; ``save`` returns that path, creates the missing folder, and
    ``load`` finds the file from the name the user typed as well."""
    _, log = paper_run
    typed = tmp_path / "new" / "deeper" / "run.log"
    written = log.save(typed)
    assert written == typed.with_name("run.log.npz") and written.is_file()
    for path in (typed, written, str(typed)):
        np.testing.assert_array_equal(ai.Log.load(path).tau, log.tau)
    with pytest.raises(ai.InvalidArgument, match="path: expected a log written by Log.save"):
        ai.Log.load(tmp_path / "absent.npz")
    with pytest.raises(ai.InvalidArgument, match=r"path: expected a file path .*got 7$"):
        log.save(7)
    with pytest.raises(ai.InvalidArgument, match=r"path: expected a file path .*got ''$"):
        log.save("")  # (it wrote "..npz" and raised a raw ValueError)
    with pytest.raises(ai.InvalidArgument, match=r"^path: expected a log written by Log.save"):
        ai.Log.load(b"run.npz")  # (a raw TypeError)
    (tmp_path / "metrics.json").write_text("{}")  # NumPy's message spoke of pickles
    with pytest.raises(ai.InvalidArgument, match=r"metrics.json: not an .npz archive$"):
        ai.Log.load(tmp_path / "metrics.json")


def test_simulation_is_deterministic(paper_run):
    scenario, log = paper_run
    short = scenario.replace(task_duration=0.5)
    a, b = ai.simulate(short), ai.simulate(short)
    np.testing.assert_array_equal(a.tau, b.tau)
    np.testing.assert_array_equal(a.tau, log.tau[: len(a.t)])


@pytest.mark.slow
def test_paper_identification_excites_all_eleven_combinations(identification_runs):
    """9 base parameters + 2 wrench components, all excited by the end of the motion."""
    scenario, log, _ = identification_runs["paper-adaptive"]
    end = round(scenario.identification.free_motion.duration / scenario.dt) - 1
    assert log.excitation[end, 0] == 11


@pytest.mark.slow
def test_free_phase_never_touches_the_surface(identification_runs):
    for scenario, log, metrics in identification_runs.values():
        if scenario.identification.free_motion is not None:
            assert metrics["free_phase_contact_force"] == 0.0
            held = (
                {"fixed"} if scenario.identification.batch_fit else set()
            )  # the approach after a fit
            assert set(log.phase) == {scenario.identification.free_phase.value, "contact"} | held


@pytest.mark.slow
def test_phases_follow_the_scenario_with_a_user_controller(identification_runs):
    """A controller passed to simulate runs the scenario's laws, switching on time."""
    scenario = identification_runs["paper-adaptive"][0].replace(
        free_motion=ai.reference.ExcitingTrajectory.random(
            np.array([0.7, -1.6]), duration=0.5004, amplitude=0.1, seed=1
        ),
        approach_phase=ai.Phase.FIXED,
        task_duration=0.2,
    )
    controller = ai.simulation.build_controller(scenario)
    controller.phase = "contact"
    # A 0.5 s motion cannot excite all 11 identifiable combinations: the monitor says so.
    with pytest.warns(ai.errors.InsufficientExcitation, match="identifiable combinations"):
        log = ai.simulate(scenario, controller=controller)
    assert log.phase[0] == "identify"
    assert "fixed" in set(log.phase)  # the approach phase is applied
    assert log.phase[-1] == "contact"


@pytest.mark.slow
def test_force_loop_needs_the_normal_component(identification_runs):
    scenario = ai.scenarios.get("paper").replace(wrench=("fx",))
    with pytest.raises(ai.errors.NotObservable, match="do not contain the contact normal"):
        ai.simulate(scenario)


@pytest.mark.slow
def test_identification_improves_the_model(identification_runs):
    _, _, m = identification_runs["paper-adaptive"]
    # Held-out trajectory: the identified model predicts torques several times better
    # (measured: 99× smaller RMS error).
    assert m["torque_error_reduction"] > 10.0


@pytest.mark.slow
def test_identification_reduces_the_force_bias(identification_runs):
    _, _, identified = identification_runs["paper-adaptive"]
    _, _, skipped = identification_runs["paper-skip-identification"]
    # Without identification the payload's weight (0.5 kg · 9.81 = 4.9 N) is mistaken for
    # contact force: the true force is several times the set point.
    assert skipped["final_estimation_error"] > 4.0
    assert identified["final_estimation_error"] < skipped["final_estimation_error"] / 10


@pytest.mark.slow
def test_identified_model_gives_the_right_force_estimate(identification_runs):
    """After identification the contact-phase estimate is within 2 % of the true force
    (measured 1.1 %), and the force regulation of Figs. 2–5 holds again."""
    _, _, m = identification_runs["paper-adaptive"]
    assert m["final_estimation_error"] < 0.02
    assert m["final_estimate_error"] < 0.01
    assert m["final_force_error"] < 0.03
    assert m["final_tangential_estimate"] < 0.016


@pytest.mark.slow
def test_law_8_lets_the_wrench_absorb_the_payload(identification_runs):
    """Law (8) as printed adapts ĥ in free motion too: the payload's weight, statically a
    constant force at the tip, goes into ĥ rather than into π̂."""
    scenario, log, m = identification_runs["paper-adaptive-law8"]
    end = round(scenario.identification.free_motion.duration / scenario.dt) - 1
    weight = 0.5 * 9.81
    assert abs(log.h_hat[end, 2]) > 0.5 * weight
    _, _, identify = identification_runs["paper-adaptive"]
    assert identify["torque_error_reduction"] > 2 * m["torque_error_reduction"]


@pytest.mark.slow
def test_realistic_sensor_noise_keeps_the_estimate_within_5_percent():
    """Encoder resolution 1e-5 rad and velocity noise 1e-3 rad/s (seeded): the normal-force
    estimate stays within 5 % of the set point over the last second (measured 3.2 %)."""
    scenario = ai.scenarios.get("paper").replace(
        encoder_resolution=1e-5, velocity_noise=1e-3, seed=1
    )
    log = ai.simulate(scenario)
    m = all_metrics(log, scenario)
    assert m["final_estimate_error"] < 0.05
    assert m["final_force_error"] < 0.05
    # The noise really reached the controller (the estimate is not the noise-free one),
    # and the same seed reproduces the run exactly.
    clean = ai.simulate(ai.scenarios.get("paper"))
    assert np.abs(log.h_hat - clean.h_hat).max() > 1e-3
    np.testing.assert_array_equal(ai.simulate(scenario).tau, log.tau)


def test_noise_settings_are_validated():
    with pytest.raises(ai.InvalidArgument, match="^velocity_noise: "):
        ai.scenarios.get("paper").replace(velocity_noise=-1.0)
    with pytest.raises(ai.InvalidArgument, match="^seed: "):
        ai.scenarios.get("paper").replace(seed=0.5)


def test_log_save_expands_the_home_folder(paper_run, tmp_path, monkeypatch):
    """``save("~/x/run.npz")`` made a folder named "~" in the working directory."""
    _, log = paper_run
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    monkeypatch.chdir(tmp_path)
    written = log.save("~/runs/run.npz")
    assert written == tmp_path / "home" / "runs" / "run.npz" and written.is_file()
    assert not (tmp_path / "~").exists()
    np.testing.assert_array_equal(ai.Log.load("~/runs/run").tau, log.tau)


def test_a_run_of_no_control_step_is_refused_by_name():
    """A task shorter than one control period is refused by the scenario (it would run
    zero steps and the metrics fail with an IndexError)."""
    with pytest.raises(ai.InvalidArgument, match=r"^task_duration: expected a run of at least"):
        ai.scenarios.get("paper").replace(task_duration=1e-4)
