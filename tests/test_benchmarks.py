"""Smoke tests of the benchmark scripts (no timing is asserted: machines here are noisy)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.cli import main

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
import harness as benchmark  # noqa: E402  (the harness is not part of the package)


def check_schema(report: dict) -> None:
    assert report["schema"] == benchmark.SCHEMA_VERSION
    assert {"cpu", "python", "pinocchio", "numpy"} <= set(report["machine"])
    for timing in report["timings"]:
        assert set(timing) == {
            "scene",
            "case",
            "median",
            "p95",
            "p99",
            "ratio_to_regressor",
            "calls",
        }
        assert 0 < timing["median"] <= timing["p95"] <= timing["p99"]
    floors = [t for t in report["timings"] if t["case"] == "floor: computeJointTorqueRegressor"]
    assert floors and all(abs(t["ratio_to_regressor"] - 1.0) < 1e-12 for t in floors)


@pytest.mark.slow
def test_bench_script_writes_a_valid_report_and_compares(tmp_path):
    script = ROOT / "benchmarks" / "bench_step.py"
    out = tmp_path / "report.json"
    command = [
        sys.executable,
        str(script),
        "--scenes",
        "paper_2dof",
        "chain3",
        "--repeats",
        "3",
        "--batch",
        "2",
        "--no-scenario",
        "--save",
        str(out),
    ]
    subprocess.run(command, check=True, capture_output=True, text=True)
    check_schema(json.loads(out.read_text()))
    plot = tmp_path / "growth.png"
    result = subprocess.run(
        [*command, "--compare", str(out), "--plot", str(plot)],
        check=True,
        capture_output=True,
        text=True,
    )
    assert "change" in result.stdout and plot.stat().st_size > 5_000


@pytest.mark.slow
def test_cli_bench_runs_the_checkout_harness(tmp_path, capfd, monkeypatch):
    """``adaptive-interaction bench`` forwards to benchmarks/bench_step.py of the checkout
    it is run from, and refuses clearly outside one."""
    monkeypatch.chdir(ROOT)
    out = tmp_path / "bench.json"
    command = ["bench", "--scenes", "paper_2dof", "--repeats", "2", "--batch", "2"]
    assert main([*command, "--save", str(out)]) == 0
    report = json.loads(out.read_text())
    check_schema(report)
    assert report["scenario"]["paper"]["real_time_factor"] > 0
    captured = capfd.readouterr()
    assert "× regressor" in captured.out
    # It says which harness it runs (a stray benchmarks/ above the working directory wins).
    assert f"bench: running {ROOT / 'benchmarks' / 'bench_step.py'}" in captured.err
    assert main(["bench", "--repeats", "0"]) == 2
    error = [line for line in capfd.readouterr().err.strip().splitlines() if "running" not in line]
    assert len(error) == 1 and "--repeats: expected an integer >= 1, got 0" in error[0]


def test_cli_bench_outside_a_checkout_is_a_user_error(tmp_path, capfd, monkeypatch):
    monkeypatch.chdir(tmp_path)
    import adaptive_interaction.cli.bench as bench

    monkeypatch.setattr(bench, "__file__", str(tmp_path / "cli" / "bench.py"))
    assert main(["bench"]) == 2
    error = capfd.readouterr().err
    assert error.count("\n") == 1 and "benchmarks/bench_step.py" in error


@pytest.mark.filterwarnings("ignore::adaptive_interaction.errors.DivergingDamping")  # one state
def test_naive_baseline_computes_the_same_torque(robots):
    """The baseline is a fair one: same torque as the library's free-phase step."""
    for name in ("paper_2dof", "panda", "xarm7"):
        robot = robots[name]
        regressor = ai.Regressor(robot)
        gains = ai.Gains()
        naive = benchmark.NaiveController(regressor, gains)
        ctrl = ai.AdaptiveInteractionController(regressor, gains=gains, phase="free")
        state = benchmark._state(robot)
        for _ in range(3):
            np.testing.assert_allclose(
                naive.step(*state, 1e-3), ctrl.step(*state, 1e-3), rtol=1e-9, atol=1e-9
            )


def test_chain_robot_regressor_identity():
    robot = benchmark.chain_robot(12)
    regressor = ai.Regressor(robot)
    rng = np.random.default_rng(0)
    q, dq, ddq = rng.normal(size=(3, 12))
    import pinocchio as pin

    expected = pin.rnea(robot.model, robot.model.createData(), q, dq, ddq) + 0.1 * dq
    np.testing.assert_allclose(
        regressor(q, dq, dq, ddq) @ regressor.true_parameters(), expected, atol=1e-9
    )
