"""Bad inputs, each refused with the argument named."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.cli import main

from . import arms


@pytest.mark.parametrize("value", ["10", True, [True, False]])
def test_gains_refuse_strings_and_booleans(value):
    with pytest.raises(ai.InvalidArgument, match="gains.k_d"):
        ai.Gains(k_d=value)


def test_a_period_too_long_for_the_sliding_surface_is_refused(paper_robot):
    """dt = 1 s with Λ = 10 /s moved π̂ by 2.2 in one step; Λ dt <= 0.5 is required, on the
    first step too (dt = 1.0 equals the internal initial value)."""
    ctrl = ai.AdaptiveInteractionController(ai.Regressor(paper_robot), gains=ai.Gains.paper())
    q = np.array([0.3, -1.2])
    zero = np.zeros(2)
    for dt in (1.0, 10.0, 0.06):
        with pytest.raises(ai.InvalidArgument, match="dt: expected a control period"):
            ctrl.step(q, zero, q, zero, zero, dt)
    assert np.all(np.isfinite(ctrl.step(q, zero, q, zero, zero, 0.05)))


def test_continuous_joints_need_unit_cos_sin_pairs(robots):
    """q = zeros(nq) on an arm with continuous joints is cos = sin = 0: refused, not 157 N m."""
    kinova = robots["kinova"]
    ctrl = ai.AdaptiveInteractionController(ai.Regressor(kinova))
    q = kinova.reference_posture
    zero = np.zeros(kinova.nv)
    with pytest.raises(ai.InvalidArgument, match="q: expected unit \\(cos, sin\\) pairs"):
        ctrl.step(np.zeros(kinova.nq), zero, q, zero, zero, 1e-3)
    assert np.all(np.isfinite(ctrl.step(q, zero, q, zero, zero, 1e-3)))


def test_continuous_joints_nan_and_plant_reset(robots):
    """On continuous joints a NaN in ``q`` is named as non-finite (not with the
    "unit (cos, sin) pairs" hint), and the plant's ``reset`` refuses a pair off the unit
    circle as the controller does (held, it would put the tip 9.8 mm off until a step
    renormalised it)."""
    kinova = robots["kinova"]
    ctrl = ai.AdaptiveInteractionController(ai.Regressor(kinova))
    q, zero = kinova.reference_posture.copy(), np.zeros(kinova.nv)
    bad = q.copy()
    bad[0] = np.nan
    with pytest.raises(ai.NonFiniteValue, match="q"):
        ctrl.step(bad, zero, q, zero, zero, 1e-3)
    plant = ai.simulation.PinocchioPlant(kinova, None)
    off = q.copy()
    off[:2] *= 1.1  # the first joint's (cos, sin) at radius 1.1
    with pytest.raises(ai.InvalidArgument, match="q: expected unit \\(cos, sin\\) pairs"):
        plant.reset(off)
    plant.reset(q)
    np.testing.assert_array_equal(plant.q, q)


def test_more_wrench_components_than_joints_are_not_observable(paper_robot):
    """Six components on a 2-DOF arm: at most two are observable at any pose (eq. 18; a
    run with them converges to a wrong wrench, fx 0.857 instead of 1.0). ``S J`` (r, nv) never
    has rank above nv, so the constructor refuses them (without waiting for
    ``check_observability``); two components on two joints are accepted."""
    regressor = ai.Regressor(paper_robot)
    with pytest.raises(
        ai.errors.NotObservable, match="6 components .* 2 joints: at most 2 are obs"
    ):
        ai.AdaptiveInteractionController(regressor, wrench=("fx", "fy", "fz", "mx", "my", "mz"))
    assert ai.AdaptiveInteractionController(regressor, wrench=("fx", "fy")).wrench == ("fx", "fy")


@pytest.mark.slow
def test_the_cli_reports_the_tip_and_locked_joints_and_records_last(tmp_path, capsys):
    """The chosen tip and locked joints are printed and in metrics.json, and the results
    are written before the optional replay runs."""
    out = tmp_path / "run"
    assert main(["run", "panda-table", "--out", str(out), "--no-progress"]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["arm"]["tip_frame"] == "panda_hand_tcp"
    assert metrics["arm"]["locked_joints"] == {
        "panda_finger_joint1": [0.001],
        "panda_finger_joint2": [0.001],
    }
    printed = capsys.readouterr().out
    assert "tip frame 'panda_hand_tcp'" in printed
    # One value a joint, as the user gives it (not a one-element tuple such as (0.001,)).
    assert "locked joints {'panda_finger_joint1': 0.001, 'panda_finger_joint2': 0.001}" in printed


@pytest.mark.parametrize(
    ("keyword", "value", "message"),
    [
        ("controller", "x", r"^controller: expected an AdaptiveInteractionController"),
        ("progress", 3, r"^progress: expected a callable"),
        ("monitor", "print", r"^monitor: expected a callable"),
    ],
)
def test_simulate_refuses_bad_arguments_up_front(keyword, value, message):
    """Typed and before the first step (``progress=3`` would otherwise fail 100 steps in)."""
    with pytest.raises(ai.InvalidArgument, match=message):
        ai.simulate(ai.scenarios.get("paper"), **{keyword: value})


def test_simulate_names_a_controller_of_another_robot(robots):
    """Sizes, joints and the tip must be the scenario's (a 2-DOF arm of other links would
    run on paper to the end: 181 N for a 0.8 N set point, estimated −60 N). The inertias
    may differ: a controller's model is its estimate (a payload is accepted)."""
    paper = ai.scenarios.get("paper")
    panda = ai.AdaptiveInteractionController(ai.Regressor(robots["panda"]))
    with pytest.raises(ai.InvalidArgument, match=r"robot paper_2dof \(nq = 2, nv = 2.*nv = 7"):
        ai.simulate(paper, controller=panda)
    other = ai.AdaptiveInteractionController(ai.Regressor(arms.load("asr-twodofs")))
    with pytest.raises(ai.InvalidArgument, match=r"controller: .* whose arm differs: joints"):
        ai.simulate(paper, controller=other)
    offset = ai.load_robot("paper_2dof", tip_offset=(0.01, 0.0, 0.0))
    moved = ai.AdaptiveInteractionController(ai.Regressor(offset))
    with pytest.raises(ai.InvalidArgument, match=r"whose arm differs: tip"):
        ai.simulate(paper, controller=moved)
    from adaptive_interaction.simulation.run import _arm_mismatch

    assert _arm_mismatch(paper.robot.with_payload(0.5), paper.robot) == ""


@pytest.mark.parametrize("plant", ["pinocchio", "mujoco"])
@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_a_plant_refuses_a_non_finite_torque_and_keeps_its_state(paper_robot, plant, bad):
    """Both plants refuse a non-finite torque by name and keep their state (taken, it
    would make the state NaN, and the next controller step would blame ``q``)."""
    contact = ai.simulation.ContactPlane((0.0, 0.0, -1.0), (0.0, 0.0, -1.0), 1000.0)
    if plant == "pinocchio":
        simulated = ai.simulation.PinocchioPlant(paper_robot, contact)
    else:
        from adaptive_interaction.simulation.mujoco import MujocoPlant

        simulated = MujocoPlant(paper_robot, contact)
    simulated.reset(np.array([0.3, -1.2]))
    with pytest.raises(ai.NonFiniteValue, match=r"^tau: expected finite values"):
        simulated.step(np.array([bad, 0.0]), 1e-3)
    np.testing.assert_array_equal(simulated.q, [0.3, -1.2])
    np.testing.assert_array_equal(simulated.dq, [0.0, 0.0])
    # a finite torque too large for the step made the state NaN silently.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # (the overflow's own warning)
        with pytest.raises(ai.SimulationDiverged, match="state non-finite .* the state is kept"):
            simulated.step(np.array([1e300, 0.0]), 1e-3)
    np.testing.assert_array_equal(simulated.q, [0.3, -1.2])
    np.testing.assert_array_equal(simulated.dq, [0.0, 0.0])
    simulated.step(np.zeros(2), 1e-3)  # and it goes on from there
    assert np.all(np.isfinite(simulated.q))


def test_force_loop_and_output_buffer_messages_name_the_real_problem(paper_robot):
    """``ForceLoop.update`` names a wrong-shape ``h_hat`` by its own name (not "wrench"),
    and an F-ordered ``out`` is refused for not being C-contiguous, not with the very shape
    and dtype it has."""
    loop = ai.ForceLoop(np.array([0.0, 0.0, -1.0]), 1.0, 0.001, 0.02)
    with pytest.raises(ai.InvalidArgument, match=r"^h_hat: expected a vector of shape \(6,\)"):
        loop.update(np.zeros(3), np.zeros(6), 1e-3)
    with pytest.raises(ai.InvalidArgument, match=r"^h_hat_rate: expected a vector"):
        loop.update(np.zeros(6), np.zeros(2), 1e-3)
    regressor = ai.Regressor(paper_robot)
    out = np.zeros((2, regressor.n_params), order="F")
    with pytest.raises(ai.InvalidArgument, match=r"^out: .* dtype float64, not C-contiguous$"):
        regressor(np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2), out=out)


def _bad_calls(robot: ai.Robot) -> list[tuple[str, object]]:
    from adaptive_interaction.control import NormalEstimation, NormalEstimator

    plane = ai.simulation.ContactPlane([0, 0, -1], [0, 0, 0], 1000.0)
    estimator = NormalEstimator(NormalEstimation(prior=[0, 0, -1]))
    push = np.r_[0.0, 0.0, -5.0, 0.0, 0.0, 0.0]
    path = ai.reference.LinearPath([0, 0, 0], [1, 0, 0], 1.0)
    return [
        ("velocity", lambda: estimator.update(push, 1e-3, np.array([0.1, 0.0]))),
        ("velocity", lambda: estimator.update(push, 1e-3, np.array([np.nan, 0.0, 0.0]))),
        ("x", lambda: plane.penetration(np.zeros(2))),
        ("x", lambda: plane.penetration(None)),
        ("normal", lambda: path.sample_shifted(0.1, np.zeros(2), (0.0, 0.0, 0.0))),
        ("gain", lambda: ai.estimation.MomentumObserver(robot, gain=True)),
        ("gain", lambda: ai.estimation.MomentumObserver(robot, gain="50")),
        ("safeguards.torque_limit", lambda: ai.Safeguards(torque_limit=True)),
        ("safeguards.torque_limit", lambda: ai.Safeguards(torque_limit="5")),
        ("safeguards.parameter_lower", lambda: ai.Safeguards(parameter_lower=[True, False])),
        ("gain", lambda: ai.estimation.MomentumObserver(robot, gain=[1.0, [2.0, 3.0]])),  # ragged
        ("safeguards.parameter_lower", lambda: ai.Safeguards(parameter_lower=[1.0, [2.0]])),
    ]


@pytest.mark.parametrize("index", range(12))
def test_more_bad_inputs_are_named(paper_robot, index):
    """Each of these is a library error naming the argument, not a bare NumPy or Python
    error (a shape mismatch, an IndexError, an AttributeError) nor a value taken (True as a
    gain of 1, the text "5" as a limit, a NaN velocity ignored)."""
    name, call = _bad_calls(paper_robot)[index]
    with pytest.raises(ai.AdaptiveInteractionError, match=f"^{name}: expected"):
        call()


def test_lists_are_still_taken_where_vectors_are(paper_robot):
    """The new checks refuse wrong shapes and kinds, not plain lists of numbers."""
    from adaptive_interaction.control import NormalEstimation, NormalEstimator

    plane = ai.simulation.ContactPlane([0, 0, -1], [0, 0, 0], 1000.0)
    assert plane.penetration([0.0, 0.0, -0.002]) == pytest.approx(0.002, rel=1e-15)
    estimator = NormalEstimator(NormalEstimation(prior=[0, 0, -1]))
    estimator.update(np.r_[0.0, 0.0, -5.0, 0.0, 0.0, 0.0], 1e-3, [0.0, 0.0, 0.0])
    position, _, _ = ai.reference.LinearPath([0, 0, 0], [1, 0, 0], 1.0).sample_shifted(
        1.0, [0.0, 0.0, 1.0], (0.01, 0.0, 0.0)
    )
    np.testing.assert_allclose(position, [1.0, 0.0, 0.01], atol=1e-15)
    observer = ai.estimation.MomentumObserver(paper_robot, gain=[40, 50])  # a list of ints is taken
    observer.reset(np.zeros(2), np.zeros(2))
    with pytest.raises(ai.InvalidArgument, match="for gain 50 1/s"):  # read as diag(40, 50)
        observer.update(np.zeros(2), np.zeros(2), np.zeros(2), 0.041)


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_a_missing_engine_is_one_clear_error_before_any_run(command):
    """Without MuJoCo installed, ``--plant mujoco`` is refused in one line with exit 2 and
    the extra to install, by ``sweep`` as by ``run`` (not every run counted as diverged, a
    table of dashes and exit 0). MuJoCo is hidden in a fresh process."""
    import subprocess
    import sys

    extra = ["--runs", "2"] if command == "sweep" else []
    code = (
        "import sys; sys.modules['mujoco'] = None\n"
        "from adaptive_interaction.cli import main\n"
        f"sys.exit(main([{command!r}, 'paper', '--plant', 'mujoco', *{extra!r}]))"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False
    )
    assert result.returncode == 2, result.stderr[-1000:]
    assert 'install the [mujoco] extra (pip install ".[mujoco]"' in result.stderr
    assert "diverged" not in result.stdout


def test_a_log_larger_than_half_the_memory_is_refused_before_the_run(monkeypatch):
    """The log is preallocated (its rows written in place), so a duration whose log cannot
    fit is refused before any step: on a machine of 1 MiB, 6.5 s of paper (about 4 MiB of
    log). (A 1e4 s run reached 7.4 GB in 25 s and was still allocating.)"""
    from adaptive_interaction.simulation import log

    monkeypatch.setattr(log, "_physical_memory", lambda: 2**20)
    with pytest.raises(ai.InvalidArgument, match=r"^duration: expected a run whose log fits"):
        ai.simulate(ai.scenarios.get("paper"))
    monkeypatch.setattr(log, "_physical_memory", lambda: None)  # an OS that does not tell
    assert log.Recorder(10, {"nq": 2, "nv": 2, "n_params": 24})["q"].shape == (10, 2)


@pytest.mark.parametrize("mass", ["-0.3", "nan", "heavy"])
def test_a_link_with_a_negative_or_unreadable_mass_is_refused_by_name(tmp_path, mass):
    """Pinocchio builds a model from a negative ``<mass>`` (with a centre of mass at 1e31 m);
    the loader refuses it and names the link, not "moves no mass" later."""
    from .small_arms import planar_3r

    text = planar_3r(middle_mass=0.05).replace('<mass value="0.05"/>', f'<mass value="{mass}"/>')
    assert f'"{mass}"' in text
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    with pytest.raises(ai.ModelError, match=rf"link 'l2' of arm.urdf has mass '{mass}' kg"):
        ai.load_robot(path)
