"""The command line, as a user runs it."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

import adaptive_interaction as ai
from adaptive_interaction.cli import main


def test_run_paper_writes_figures_metrics_and_log(tmp_path, capsys):
    out = tmp_path / "paper"
    assert main(["run", "paper", "--out", str(out), "--no-progress"]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["scenario"] == "paper"
    assert abs(metrics["final_normal_force"] - 0.8) < 0.008
    for name in (
        "fig2_normal_force",
        "fig3_tangential_force",
        "fig4_joint_errors",
        "fig5_trajectory",
    ):
        assert (out / f"{name}.png").stat().st_size > 10_000
    assert ai.Log.load(out / "log.npz").t.shape[0] == 6000
    printed = {line.split()[0]: line.split()[1:] for line in capsys.readouterr().out.splitlines()}
    # Each metric with its unit (a ratio to h_d beside newtons would read as a force).
    assert printed["final_normal_force"][1:] == ["N"]
    assert printed["task_peak_force"][1:] == ["×", "h_d"]
    assert printed["final_joint_error"][1:] == ["rad|m"]


def test_scenarios_lists_names(capsys):
    assert main(["scenarios"]) == 0
    listed = capsys.readouterr().out.split()
    assert "paper" in listed and "paper-adaptive" in listed


def test_version_is_the_installed_distributions(capsys):
    """``--version`` prints the package's version and exits 0 (argparse's action)."""
    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0
    assert capsys.readouterr().out.strip() == f"adaptive-interaction {ai.__version__}"


def test_unknown_scenario_is_one_line_and_exit_2(tmp_path, capsys):
    assert main(["run", "nope", "--out", str(tmp_path), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("adaptive-interaction: error: scenario:")


def test_unwritable_output_folder(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert main(["run", "paper", "--out", str(blocker / "sub"), "--no-progress"]) == 2
    assert "--out: cannot create" in capsys.readouterr().err


@pytest.mark.slow
def test_sweep_writes_table_and_json(tmp_path, capsys):
    """The files are named after how the campaign was drawn (exact drives here), and the
    summary records it."""
    assert (
        main(
            [
                "sweep",
                "paper",
                "--runs",
                "2",
                "--seed",
                "1",
                "--workers",
                "2",
                "--out",
                str(tmp_path),
                "--no-progress",
                "--drive-error",
                "0",
            ]
        )
        == 0
    )
    report = json.loads((tmp_path / "sweep-paper-safeguards-drive-error-0.json").read_text())
    assert report["summary"]["runs"] == 2 and len(report["runs"]) == 2
    assert report["summary"]["drive_error"] == 0.0
    table = (tmp_path / "sweep-paper-safeguards-drive-error-0.md").read_text()
    assert "| final force error |" in table and "drives exact" in table
    assert "0 diverged" in capsys.readouterr().out


def _one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith("adaptive-interaction: error: ")
    return err[0]


def test_user_errors_are_one_line_and_exit_2(tmp_path, capfd):
    """capfd (file descriptors): the URDF parser writes from C++; none of it may leak."""
    broken = tmp_path / "broken.urdf"
    broken.write_text("<robot name='x'><link name=")
    cases = [
        (["sweep", "nope", "--runs", "1"], "scenario:"),
        (["sweep", "paper", "--runs", "0"], "--runs:"),
        (["sweep", "paper", "--runs", "1", "--seed", "-3"], "--seed:"),
        (["sweep", "paper", "--runs", "1", "--workers", "0"], "--workers:"),
        # A refusal of what a flag set starts with the flag (the Python argument after it).
        (
            ["run", "--robot", str(broken), "--out", str(tmp_path), "--no-progress"],
            "--robot (urdf): cannot build",
        ),
        (["run", "--robot", str(tmp_path / "missing.urdf"), "--no-progress"], "--robot (robot):"),
        (["run", "--robot", "paper_2dof", "--tip-frame", "x"], "--tip-frame (tip_frame): no frame"),
        (["run", "paper", "--drive-error", "-2"], "--drive-error: expected a relative error"),
        (["run", "paper", "--speed", "0", "--no-progress"], "--speed:"),
        # --speed without --viz is refused whatever its value; the
        # --robot numbers are checked before the task's sizing, by their flags.
        (["run", "paper", "--speed", "1", "--no-progress"], "--speed: expected --viz"),
        (["run", "paper", "--speed", "0", "--viz", "--no-progress"], "--speed: expected a finite"),
        (["run", "--robot", "ur5", "--force", "-1", "--no-progress"], "--force: expected a finite"),
        (["run", "--robot", "ur5", "--stiffness", "0", "--no-progress"], "--stiffness:"),
        (["run", "--robot", "ur5", "--duration", "0", "--no-progress"], "--duration:"),
        (["run", "--robot", "ur5", "--force", "inf", "--no-progress"], "--force: expected a fi"),
        (["run", "paper", "--viz", "--speed", "inf", "--no-progress"], "--speed: expected a fi"),
    ]
    for argv, start in cases:
        assert main(argv) == 2, argv
        line = _one_error_line(capfd)
        assert line.split("error: ", 1)[1].startswith(start), (argv, line)


def test_python_dash_m_runs_the_command():
    """``python -m adaptive_interaction.cli`` runs the command (the cli is a package)."""
    done = subprocess.run(
        [sys.executable, "-m", "adaptive_interaction.cli", "scenarios"],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert done.returncode == 0 and done.stdout.startswith("paper ")


def test_a_run_that_has_not_settled_says_so(tmp_path, capsys):
    """A task cut short (0.5 s, before the tip has even pressed) ends 100 % off its set
    point: beside the metrics, the run says it had not settled. A
    force held within the stiction bound, or within 5 %, gets no note."""
    from adaptive_interaction.cli.run import _settling_note

    assert main(["run", "--robot", "paper_2dof", "--duration", "0.5", "--out", str(tmp_path)]) == 0
    assert "note: the force had not settled" in capsys.readouterr().out
    # --duration is advised where the run takes it (--robot's task), not for a registered one.
    assert "--duration" in _settling_note(
        {"arm": {}, "desired_force": 5.0, "final_force_error": 1.0, "final_normal_estimate": 0}
    )
    assert "--duration" not in _settling_note(
        {"desired_force": 5.0, "final_force_error": 1.0, "final_normal_estimate": 0.0}
    )
    # No contact while the estimate reads a force (drives 2 % off on the paper arm: 0 N
    # pressed, 4.86 N estimated): a biased estimate, however long the run settles.
    biased = {"desired_force": 0.8, "final_force_error": 1.0, "final_normal_force": 0.0}
    note = _settling_note({**biased, "arm": {}, "final_normal_estimate": 4.864})
    assert (
        note.startswith(
            "note: the tool is not pressing (true force 0 N) while the estimate reads 4.86 N"
        )
        and "had not settled" not in note
    )
    held = {"desired_force": 5.0, "final_stiction_bound": 0.5}
    assert _settling_note({**held, "final_force_error": 0.04}) == ""
    assert _settling_note({**held, "final_force_error": 0.09}) == ""  # 0.45 N <= 0.5 N
    assert "12.0% of the set point" in _settling_note({**held, "final_force_error": 0.12})
    # The estimate at the set point, the true force off: what the estimate cannot see.
    sensed = {**held, "final_force_error": 0.2, "final_normal_estimate": 5.0}
    assert "inside the estimate's error bar" in _settling_note({**sensed, "final_error_bound": 1.5})
    assert "beyond the estimate's error bar" in _settling_note({**sensed, "final_error_bound": 0.5})
    # The estimate off the set point by more than 5 %: the loop had not settled, whatever
    # stiction hides (Z1's 13 % went unsaid).
    moving = {**held, "final_force_error": 0.09, "final_normal_estimate": 5.6}
    assert "had not settled" in _settling_note(moving) and "the estimate 12.0%" in (
        _settling_note(moving)
    )
    # Stiction beyond the set point (Allegro's ±300 N against 5 N) is said, on its own line.
    stuck = {**held, "final_stiction_bound": 300.0, "final_force_error": 0.5}
    notes = _settling_note({**stuck, "final_normal_estimate": 5.0}).splitlines()
    assert len(notes) == 1 and "stiction leaves the estimate 300 N uncertain" in notes[0]


@pytest.mark.slow
def test_a_torque_beyond_the_urdf_effort_limit_is_said(tmp_path, capsys):
    """The simulation delivers any torque; a real drive saturates at its effort limit. A
    shoulder limited to 0.05 N m holding a 0.6 kg arm is commanded many times that, and
    the run says so, naming the joint and the limit (``peak_effort_fraction`` in the
    metrics); with the URDF's own 5 N m, nothing is said."""
    from .small_arms import LIGHT_3R

    weak = tmp_path / "weak.urdf"
    weak.write_text(LIGHT_3R.replace('effort="5"', 'effort="0.05"', 2))
    out = tmp_path / "run"
    assert main(["run", "--robot", str(weak), "--duration", "0.5", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "note: joint 'j2' was commanded" in printed and "effort limit (0.05)" in printed
    share = json.loads((out / "metrics.json").read_text())["peak_effort_fraction"]
    assert share > 1.0
    strong = tmp_path / "strong.urdf"
    strong.write_text(LIGHT_3R)
    assert main(["run", "--robot", str(strong), "--duration", "0.5", "--out", str(out)]) == 0
    assert "was commanded" not in capsys.readouterr().out


def test_franka_with_a_missing_urdf_is_refused_by_name(tmp_path, capsys):
    """``franka --sim --urdf /nope.urdf``: the path is checked before anything starts (it
    failed on importing MuJoCo, where the extra was missing, with a traceback)."""
    missing = tmp_path / "nope.urdf"
    code = main(["franka", "--sim", "--urdf", str(missing), "--out", str(tmp_path / "run")])
    assert code == 2
    assert f"urdf: expected an existing URDF file, got {missing}" in capsys.readouterr().err


def test_a_tip_frame_on_the_first_link_says_which_joints_were_locked(tmp_path, capsys):
    """``--tip-frame l1`` on a 3R: ``run --robot`` locks the joints off the tip's chain,
    leaving one; the refusal says so (it said only ``nv = 1``)."""
    from .small_arms import LIGHT_3R

    urdf = tmp_path / "light3.urdf"
    urdf.write_text(LIGHT_3R)
    assert main(["run", "--robot", str(urdf), "--tip-frame", "l1", "--out", str(tmp_path)]) == 2
    assert (
        "--robot (robot): expected an arm with at least 2 degrees of freedom, got light3 with "
        "nv = 1: "
        "the joints ['j2', 'j3'] are locked (off the chain of the tip frame 'l1', or as asked)"
    ) in capsys.readouterr().err


def test_a_run_that_diverges_keeps_its_rows(tmp_path):
    """K_D 10⁴ times the paper's on its 1 ms step diverges within 6 ms: the error carries
    the rows before the failing step (all finite), and ``run`` writes them to its folder
    and names the file (the folder stayed empty)."""
    import warnings

    import numpy as np

    from adaptive_interaction.cli.run import _simulate

    paper = ai.scenarios.get("paper")
    gains = paper.gains
    wild = paper.replace(gains=ai.Gains(k_d=1e5, lam=gains.lam, k_pi=gains.k_pi, k_h=gains.k_h))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(ai.errors.SimulationDiverged) as info:
            _simulate(wild, False, out=tmp_path)
    saved = ai.Log.load(tmp_path / "log.npz")
    assert 0 < len(saved.t) < 10 and np.all(np.isfinite(saved.q))
    assert f"rows before it: {tmp_path / 'log.npz'}" in str(info.value)
    assert len(info.value.__cause__.log.t) == len(saved.t)
