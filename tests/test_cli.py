"""The command line, as a user runs it."""

from __future__ import annotations

import json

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
    assert "final_normal_force" in capsys.readouterr().out


def test_scenarios_lists_names(capsys):
    assert main(["scenarios"]) == 0
    listed = capsys.readouterr().out.split()
    assert "paper" in listed and "paper-adaptive" in listed


def test_unknown_scenario_is_one_line_and_exit_2(tmp_path, capsys):
    assert main(["run", "nope", "--out", str(tmp_path), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("adaptive-interaction: error: scenario:")


def test_unwritable_output_folder(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert main(["run", "paper", "--out", str(blocker / "sub"), "--no-progress"]) == 2
    assert "--out: cannot create" in capsys.readouterr().err
