"""One's own arm with what it really carries: ``run --robot PATH --payload KG`` (and a mass
error) identifies first, on any joint type, with the designed motion cached per arm, and
campaigns run on it (``sweep --robot``, ``ai.sweep(scenario)``)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.cli import main
from adaptive_interaction.reference import ExcitationLimits
from adaptive_interaction.reference.optimal_exciting import optimal_exciting_trajectory
from adaptive_interaction.scenarios import motion_cache

from .small_arms import LIGHT_3R, RP_SHORT_SLIDER


@pytest.fixture
def rp_slider(tmp_path) -> ai.Robot:
    path = tmp_path / "rp_short.urdf"
    path.write_text(RP_SHORT_SLIDER)
    return ai.load_robot(path)


def test_each_joint_s_bounds_are_in_its_own_unit(rp_slider):
    """The slide's margin is 1 cm, not the revolute 0.1 rad read as 10 cm (which left its
    0.2 m of travel no room); its speed and acceleration caps are a linear axis's."""
    margin, velocity, acceleration = ExcitationLimits().per_joint(rp_slider)
    assert rp_slider.prismatic.tolist() == [False, True]
    np.testing.assert_array_equal(margin, [0.1, 0.01])
    np.testing.assert_array_equal(velocity, [2.0, 0.5])
    np.testing.assert_array_equal(acceleration, [8.0, 2.0])
    # A margin beyond a fifth of the range is cut to it, so a short joint keeps room.
    wide = ExcitationLimits(prismatic_margin=0.1).per_joint(rp_slider)[0]
    assert wide[1] == pytest.approx(0.2 * 0.2, rel=1e-12)


def test_a_motion_about_the_slide_s_middle_is_designed(rp_slider):
    """Mid-travel (0.1 m of 0.2): a margin of 0.1 m applied to metres as to radians would
    refuse any motion here; the slide's margin is sized to its travel."""
    motion, quality = optimal_exciting_trajectory(
        rp_slider, np.array([0.3, 0.1]), 2.0, harmonics=2, starts=2, max_iterations=3
    )
    assert np.max(np.abs(motion.amplitudes[1])) > 0.0 and quality.n_base > 0


def test_the_joint_that_leaves_no_room_is_named(rp_slider):
    with pytest.raises(
        ai.InvalidArgument,
        match=r"joint 'slide' at 0.196 m, within its margin 0.01 m of its limits \[0, 0.2\] m",
    ):
        optimal_exciting_trajectory(
            rp_slider, np.array([0.3, 0.196]), 2.0, harmonics=2, starts=2, max_iterations=3
        )


@pytest.mark.parametrize(
    ("field", "value"),
    [("position_margin", 0.0), ("prismatic_margin", -1.0), ("torque_fraction", 1.5)],
)
def test_limits_are_checked_by_name(field, value):
    with pytest.raises(ai.InvalidArgument, match=field):
        ExcitationLimits(**{field: value})


def test_the_design_reports_its_progress(rp_slider):
    calls: list[tuple[int, int]] = []
    optimal_exciting_trajectory(
        rp_slider,
        np.array([0.3, 0.1]),
        2.0,
        harmonics=2,
        starts=2,
        max_iterations=3,
        progress=lambda done, total: calls.append((done, total)),
    )
    assert calls[0] == (1, 5) and calls[-1] == (5, 5)
    assert [done for done, _ in calls] == sorted(done for done, _ in calls)


@pytest.mark.slow
def test_a_designed_motion_is_read_back_bit_for_bit(rp_slider, tmp_path, monkeypatch):
    monkeypatch.setenv(motion_cache.CACHE_VARIABLE, str(tmp_path / "cache"))
    inputs = dict(harmonics=2, base_frequency=2.0, surface=None, seed=0)
    first, hit = motion_cache.designed_motion(rp_slider, [0.3, 0.1], 2.0, **inputs)
    assert not hit and len(list((tmp_path / "cache").glob("*.json"))) == 1
    again, hit = motion_cache.designed_motion(rp_slider, [0.3, 0.1], 2.0, **inputs)
    assert hit
    for field in ("posture", "amplitudes", "frequencies", "phases"):
        np.testing.assert_array_equal(getattr(again, field), getattr(first, field))
    assert again.duration == first.duration
    # Another posture, limit or model is another design.
    key = motion_cache.motion_key
    limits = ExcitationLimits()
    base = key(rp_slider, [0.3, 0.1], 2.0, limits=limits, **inputs)
    assert key(rp_slider, [0.3, 0.1 + 1e-13], 2.0, limits=limits, **inputs) == base
    assert key(rp_slider, [0.3, 0.11], 2.0, limits=limits, **inputs) != base
    other = ExcitationLimits(prismatic_margin=0.02)
    assert key(rp_slider, [0.3, 0.1], 2.0, limits=other, **inputs) != base
    heavier = rp_slider.with_payload(0.1)
    assert key(heavier, [0.3, 0.1], 2.0, limits=limits, **inputs) != base
    # A file cut short is designed again, not read.
    next((tmp_path / "cache").glob("*.json")).write_text('{"posture": [0.3')
    _, hit = motion_cache.designed_motion(rp_slider, [0.3, 0.1], 2.0, **inputs)
    assert not hit


def test_with_mass_scale_is_a_density_error(rp_slider):
    heavier = rp_slider.with_mass_scale(1.2)
    for original, scaled in zip(rp_slider.model.inertias, heavier.model.inertias, strict=True):
        assert scaled.mass == pytest.approx(1.2 * original.mass, rel=1e-15)
        np.testing.assert_allclose(scaled.lever, original.lever, rtol=0, atol=0)
        np.testing.assert_allclose(scaled.inertia, 1.2 * original.inertia, rtol=1e-15)
    assert rp_slider.model.inertias[1].mass == 1.0  # the original is unchanged
    with pytest.raises(ai.InvalidArgument, match="scale"):
        rp_slider.with_mass_scale(0.0)


def test_a_urdf_without_limits_is_an_unlimited_joint():
    """The double pendulum's URDF writes ``lower=upper=0``, ``velocity=0``, ``effort=0``:
    no limits (the task treats them so); the motion's bounds then are the caps alone, not
    a zero margin and a zero speed (which divided by zero)."""
    from adaptive_interaction.reference.excitation_limits import limit_margins

    from .arms import load

    robot = load("double-pendulum-simple")
    np.testing.assert_array_equal(robot.model.upperPositionLimit, 0.0)
    margin = ExcitationLimits().per_joint(robot)[0]
    np.testing.assert_array_equal(margin, 0.1)
    motion = ai.reference.ExcitingTrajectory.random(
        robot.reference_posture, duration=2.0, amplitude=0.3, base_frequency=1.0, seed=0
    )
    with np.errstate(all="raise"):
        margins = limit_margins(robot, motion, ExcitationLimits())
    assert np.all(margins["position"] == 1.0) and np.all(np.isfinite(margins["velocity"]))
    assert np.all(margins["velocity"] < 1.0)  # the 2 rad/s cap, not an infinite margin


@pytest.mark.parametrize(
    ("arguments", "flag"),
    [
        (["run", "--payload", "0.3"], "--payload: expected to go with --robot"),
        (["run", "--robot", "ur5", "--payload", "-1"], "--payload: expected a finite number >= 0"),
        (
            ["run", "--robot", "ur5", "--mass-scale", "0"],
            "--mass-scale: expected a finite number > 0",
        ),
        (
            ["run", "--robot", "ur5", "--payload-com", "0", "0", "1"],
            "--payload-com: expected to go with a --payload > 0, got no --payload",
        ),
        (
            ["run", "--robot", "ur5", "--payload", "0.1", "--identify-limit", "speed=1"],
            "--identify-limit: expected KEY=VALUE",
        ),
        (
            ["run", "--robot", "ur5", "--payload", "0.1", "--identify-duration", "0"],
            "--identify-duration: expected a finite",
        ),
        (
            ["run", "--robot", "ur5", "--no-identify", "--identify-duration", "5"],
            "--identify-duration",
        ),
        (["sweep", "--runs", "2"], "scenario: expected a scenario name, or --robot PATH"),
        (["sweep", "paper", "--payload", "0.3"], "--payload: expected to go with --robot"),
        (["sweep", "--robot", "ur5", "--runs", "0"], "--runs: expected an integer >= 1"),
        (
            ["run", "--robot", "ur5", "--identify-duration", "5"],
            "--identify-duration: expected an identification",
        ),
        (
            ["run", "--robot", "ur5", "--identify-limit", "clearance=0.1"],
            "--identify-limit: expected an identification",
        ),
        (
            ["run", "--robot", "ur5", "--payload", "0", "--payload-com", "0", "0", "1"],
            "got --payload 0",
        ),
        (
            ["run", "--robot", "ur5", "--payload", "0.1", "--payload-com", "0", "0", "nan"],
            "--payload-com: expected three finite",
        ),
        (
            ["run", "--robot", "ur5", "--payload", "0.1", "--identify-limit", "position_margin=-1"],
            "--identify-limit: expected position_margin a number > 0",
        ),
    ],
)
def test_the_arm_options_are_refused_by_flag_before_the_sizing(arguments, flag, capsys):
    assert main([*arguments, "--no-progress"]) == 2
    assert flag in capsys.readouterr().err


@pytest.mark.slow
def test_run_robot_payload_identifies_first_and_the_second_run_reads_the_cache(
    tmp_path, capsys, monkeypatch
):
    """A light 3R with an unknown 0.3 kg at the tool (half its links' mass): the first run
    designs the motion, the second reads it; both hold the true force; without
    identification the same arm presses harder, as the estimate reads the payload's weight
    as force."""
    # A cache of its own: the session's may hold this arm's motion already (the key is
    # the arm, the task and the design, not the simulated payload).
    monkeypatch.setenv(motion_cache.CACHE_VARIABLE, str(tmp_path / "motions"))
    urdf = tmp_path / "light3.urdf"
    urdf.write_text(LIGHT_3R)
    common = ["run", "--robot", str(urdf), "--payload", "0.3", "--duration", "4", "--no-progress"]
    assert main([*common, "--out", str(tmp_path / "first")]) == 0
    first = capsys.readouterr()
    assert "identification motion designed (cached for the next run)" in first.err
    assert main([*common, "--out", str(tmp_path / "second")]) == 0
    assert "identification motion from the cache" in capsys.readouterr().err
    assert main([*common, "--no-identify", "--out", str(tmp_path / "plain")]) == 0
    assert "is not identified (--no-identify)" in capsys.readouterr().err
    metrics = {
        run: json.loads((tmp_path / run / "metrics.json").read_text())
        for run in ("first", "second", "plain")
    }
    assert metrics["first"]["final_normal_force"] == metrics["second"]["final_normal_force"]
    # 2 % of h_d: the bound on a light arm; the fit leaves ~1e-5 (measured 1e-5).
    assert metrics["first"]["final_force_error"] < 0.02
    assert metrics["first"]["scenario"].endswith("-identified")
    # The payload's weight along the normal (0.3 kg · 9.81 m/s² = 2.9 N against 5 N) is
    # what the unidentified run presses too hard by, to the tenth.
    plain = metrics["plain"]
    assert plain["final_normal_force"] - 5.0 == pytest.approx(0.3 * 9.81, rel=0.1)
    assert plain["final_normal_estimate"] == pytest.approx(5.0, rel=0.01)


def test_the_default_tip_is_the_tool_before_a_gripper_s_joint():
    """Z1's chain ends in a gripper jaw (``jointGripper``): the default tip is the
    gripper's fixed part, and the jaw's joint is locked off the chain; a finger robot,
    whose every joint is a finger's, keeps its fingertip."""
    from .arms import source

    z1 = ai.load_robot(source("z1"), lock_off_chain=True)
    assert z1.tip_frame == "gripperStator" and z1.nv == 6
    assert "jointGripper" in z1.locked_joints
    assert ai.load_robot(source("so100"), lock_off_chain=True).tip_frame == "gripper"
    assert ai.load_robot(source("finger-edu")).tip_frame == "finger_tip_link"


def _weak_shoulder(tmp_path, effort: str) -> ai.Robot:
    """The light 3R with its shoulder ``j2`` limited to ``effort`` [N m]."""
    text = LIGHT_3R.replace(
        '<origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>\n    <limit lower="-2.5" upper="2.5" '
        'effort="5"',
        '<origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>\n    <limit lower="-2.5" upper="2.5" '
        f'effort="{effort}"',
    )
    assert f'effort="{effort}"' in text
    urdf = tmp_path / f"weak{effort}.urdf"
    urdf.write_text(text)
    return ai.load_robot(urdf)


@pytest.mark.slow
def test_a_posture_the_drives_cannot_hold_is_refused_by_joint(tmp_path):
    """The light 3R with a 0.1 N m shoulder: the task starts where it holds the arm, and
    the identification posture above it too (found, with the motion's 80 % share). With
    1 mN m no pose above any start holds it: the refusal names the joint and its torque."""
    import pinocchio as pin

    weak = _weak_shoulder(tmp_path, "0.1")
    task = ai.scenarios.arm_task(weak, desired_force=1.0)
    motion, _ = ai.scenarios.fast_identification.first_motion(task, cache=False)
    holding = pin.computeGeneralizedGravity(weak.model, weak.model.createData(), motion.posture)
    assert abs(holding[1]) <= 0.8 * 0.1
    task = ai.scenarios.arm_task(_weak_shoulder(tmp_path, "0.001"), desired_force=1.0)
    with pytest.raises(
        ai.InvalidArgument, match=r"joint 'j2' needs .* of its URDF effort limit 0.001"
    ):
        ai.scenarios.fast_identification.first_motion(task, cache=False)


def test_the_log_cholesky_law_holds_a_zero_friction_at_zero(tmp_path):
    """Coulomb friction on one joint only (Tiago's torso has none): the law's map takes
    max(θ, 0) for those entries (a logarithm of 0 does not exist) and π̂ stays physical."""
    from .step_inputs import step_inputs

    text = LIGHT_3R.replace(
        '<axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="5" velocity="5"/></joint>',
        '<axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="5" velocity="5"/>'
        '<dynamics friction="0.1"/></joint>',
    )
    urdf = tmp_path / "dry3.urdf"
    urdf.write_text(text)
    regressor = ai.Regressor(ai.load_robot(urdf))
    assert regressor.coulomb_friction
    ctrl = ai.AdaptiveInteractionController(regressor, parametrization="log-cholesky")
    for k in range(100):
        ctrl.step(*step_inputs(3, seed=k), 1e-3)
        assert ai.dynamics.physical_violations(regressor, ctrl.theta_hat) == []
    names = list(regressor.parameter_names)
    friction = ctrl.theta_hat[[names.index(f"{joint}.fc") for joint in ("j1", "j2", "j3")]]
    assert friction[0] > 0.0 and np.all(friction[1:] >= 0.0)


@pytest.mark.slow
def test_the_task_starts_where_the_drives_hold_the_arm(monkeypatch):
    """Baxter's URDF lacks its shoulder's gravity spring: at the first start the search
    finds without the rule, the shoulder needs 99 % of its 50 N m to hold the arm out,
    which leaves no torque to move it by. The task starts where every drive holds the arm
    with at most 60 % of its limit (measured: 54 %)."""
    from adaptive_interaction.scenarios import any_arm, start_search
    from adaptive_interaction.scenarios.task_sizing import holds_itself

    from .arms import load

    baxter = load("baxter-right-arm")
    task = ai.scenarios.arm_task(baxter)
    assert task.task.initial_guess is not None and holds_itself(baxter, task.task.initial_guess)
    for module in (any_arm, start_search):  # the rule dropped, at the fixed start and in the search
        monkeypatch.setattr(module, "holds_itself", lambda robot, q: True)
    unruled = ai.scenarios.arm_task(baxter)
    assert unruled.task.initial_guess is not None and not holds_itself(
        baxter, unruled.task.initial_guess
    )


@pytest.mark.slow
def test_pr2_without_its_counterbalance_is_refused_by_its_elbow():
    """PR2's URDF lacks its shoulder's counterbalance: the starts its shoulder holds hang
    the arm with the elbow straight, and none of the postures above them, nor the ones a
    quarter and half of the way to the base, leaves the elbow its 0.1 rad to move."""
    from .arms import load

    task = ai.scenarios.arm_task(load("pr2-right-arm"))
    with pytest.raises(ai.InvalidArgument) as info:
        ai.scenarios.fast_identification.first_motion(task, cache=False)
    assert "a pose above the path's start for the identification motion" in str(info.value)
    assert "got joint 'r_elbow_flex_joint' at" in str(info.value)  # at the path's start
    assert "; and 25%, 50% of the way to the base: " in str(info.value)


@pytest.mark.slow
@pytest.mark.parametrize("arm", ["baxter-right-arm", "finger-edu"])
def test_an_unknown_payload_is_identified_on_arms_the_urdf_barely_holds(arm):
    """0.3 kg the model lacks, both arms without dry friction, so the identified run holds
    the force within 1e-4 of the set point (measured 2e-5 on Baxter, 2e-6 on finger_edu):
    Baxter's task starts where its shoulder holds the arm; finger_edu's 0.3 kg is 88 % of
    its own mass (its tip body 8 times heavier), where the log-Cholesky law linearised at
    the URDF alone adapted 70 times faster than designed and diverged."""
    from adaptive_interaction.analysis.metrics import contact_metrics

    from .arms import load

    task = ai.scenarios.arm_task(load(arm))
    scenario = ai.scenarios.identification_first(task, payload=0.3)
    log = ai.simulate(scenario)
    assert contact_metrics(log, scenario)["final_force_error"] < 1e-4


@pytest.mark.slow  # four short simulations (about 20 s)
def test_a_campaign_runs_on_one_s_own_arm(tmp_path, capsys):
    """A campaign takes one's own arm, as a scenario object (``ai.sweep``) and by path
    (``sweep --robot``): each run is a randomised variant of the arm's task, scored, and the
    CLI writes its summary. Two short runs in one process: the point is that the campaign
    runs on an arm no scenario names, not its statistics."""
    from concurrent.futures import ThreadPoolExecutor

    urdf = tmp_path / "light3.urdf"
    urdf.write_text(LIGHT_3R)
    robot = ai.load_robot(urdf, tip_frame="tool")
    task = ai.scenarios.arm_task(robot, duration=4.0)
    with ThreadPoolExecutor(1) as pool:
        result = ai.sweep(task, runs=2, executor=pool, drive_error=0.0)
    assert len(result.runs) == 2 and result.diverged == 0
    assert result.scenario == task.name
    # Two variants (their own seeds, surfaces and drives): each reached its surface and
    # was scored; 4 s leave under a second of contact, so the errors are not the point.
    assert all(np.isfinite(run["time_to_contact"]) for run in result.runs)
    errors = [run["final_force_error"] for run in result.runs]
    assert all(0.0 <= error <= 1.0 for error in errors) and errors[0] != errors[1]
    out = tmp_path / "campaign"
    argv = ["sweep", "--robot", str(urdf), "--tip-frame", "tool", "--runs", "2"]
    argv += ["--workers", "1", "--duration", "4", "--no-progress", "--out", str(out)]
    assert main(argv) == 0
    written = json.loads(next(out.glob("sweep-*.json")).read_text())
    assert "2 runs" in capsys.readouterr().out and "light3" in json.dumps(written)
