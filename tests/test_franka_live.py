"""The controller on a Franka's torque loop: libfranka's own client (pylibfranka) against
franky-sim, a server of the libfranka protocol over MuJoCo's FR3 (dry friction, damping,
armature; gravity added by the robot), in a child process over loopback.

Each test runs seconds of robot time; none asserts on wall-clock speed (the server steps
at 1 kHz of wall clock when the machine keeps up, and the loop follows the robot's clock).
"""

from __future__ import annotations

import faulthandler
import json
import multiprocessing
import os
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pylibfranka")
pytest.importorskip("franky_sim")

from adaptive_interaction.cli.main import main
from adaptive_interaction.errors import LiveRunFailed, RobotUnreachable
from adaptive_interaction.live import FrankaConnection, LiveLoop, SimulatedFranka
from adaptive_interaction.live.fr3 import EndEffector, franka_robot, franka_task
from adaptive_interaction.live.franka_sim import fr3_urdf, simulated_joint_dynamics
from adaptive_interaction.live.session import table_center
from adaptive_interaction.simulation import Log
from adaptive_interaction.simulation.build import build_tracker, task_start_configuration

pytestmark = pytest.mark.slow
#: Wall-clock limit of one test [s]: a run that hangs past it is a failure, not a stuck CI.
WATCHDOG = 240.0


@pytest.fixture(autouse=True)
def watchdog() -> Iterator[None]:
    """Past :data:`WATCHDOG`, print every thread's stack and kill the simulator's process:
    libfranka's receive then times out within a second and the test fails with it."""
    done = threading.Event()

    def guard() -> None:
        if done.wait(WATCHDOG):
            return
        faulthandler.dump_traceback(file=sys.stderr)
        for child in multiprocessing.active_children():
            child.kill()

    threading.Thread(target=guard, daemon=True).start()
    yield
    done.set()


#: franky-sim's default end effector (the hand, as its state reports it).
HAND = EndEffector(0.73, np.array([-0.01, 0.0, 0.03]), np.diag([0.001, 0.0025, 0.0017]))


def test_a_10_newton_press_from_above_the_table(tmp_path: Path) -> None:
    """``franka --sim --force 10``: the arm starts 5 cm above the table, tares the
    estimate 1 cm above it, approaches, presses 10 N with no force sensor, slides, holds.
    Over the last 2 s (the hold): the true contact force (MuJoCo's, read in the server)
    within 5 % of h_d (the joints' dry friction, 1.14 N m on joints 1-4, hides up to the
    stiction bound from any sensorless estimate, and the force loop regulates the tared
    estimate); that estimate within the reported stiction bound + 1 % of h_d at every step;
    the joints still (error < 1e-3 rad: no limit cycle; joint 7, the lightest, stick-slips
    by 1e-2 rad when its gains ignore its rotor inertia)."""
    out = tmp_path / "franka"
    code = main(
        [
            "franka",
            "--sim",
            "--force",
            "10",
            "--stiffness",
            "20000",
            "--out",
            str(out),
            "--no-progress",
        ]
    )
    assert code == 0
    metrics = json.loads((out / "metrics.json").read_text())
    log = Log.load(out / "log")
    # Every cycle of the 9 s task's robot time (1 kHz, less the ones the robot missed; one
    # fewer if the last cycle's period, the robot-time gap before it, was a missed one).
    timing = metrics["timing"]
    assert len(log.t) == timing["cycles"]
    assert 9000 - timing["missed"] - 1 <= len(log.t) <= 9000 - timing["missed"]
    assert 9.0 - 2e-3 <= log.t[-1] + 1e-3 <= 9.0 + 2e-3
    hold = log.t > log.t[-1] - 2.0
    normal = np.asarray(log.metadata["contact_normal"])
    true_force = log.h[hold, :3] @ normal
    assert np.all(np.isfinite(true_force))  # every cycle matched to the server's record
    assert abs(true_force.mean() - 10.0) < 0.05 * 10.0
    tare = np.asarray(log.metadata["tare"][:3])  # the bias ĥ read in free space, then held
    error = np.abs((log.h_hat[hold, :3] - tare - log.h[hold, :3]) @ normal)
    bound = np.abs(log.h_bound[hold, :3] @ np.abs(normal))
    assert np.all(error <= bound + 0.01 * 10.0)
    assert np.abs(log.q[hold] - log.q_d[hold]).max() < 1e-3
    assert (out / "cycle_time.png").stat().st_size > 10_000
    assert metrics["timing"]["compute_max"] > 0.0


def test_a_server_killed_mid_run_ends_it_with_its_log(tmp_path: Path) -> None:
    """The robot's process dies 1.5 s of wall clock after the loop's first cycle (counted
    from the cycle, not from the start: a loaded machine takes seconds to connect): the loop
    stops with a typed error within a second and a half (libfranka's UDP receive times out
    after 1 s), and the log on disk holds every cycle up to the fault and loads."""
    policy = os.sched_getscheduler(0)
    robot = franka_robot(fr3_urdf(), HAND, joints=simulated_joint_dynamics())
    task = franka_task(robot, 10.0, 20000.0, 4.0)
    tracker = build_tracker(task)
    with SimulatedFranka(task_start_configuration(task, tracker), table_center(task)) as sim:
        loop = LiveLoop(task, FrankaConnection(sim.host), tmp_path / "log")
        killed: dict[str, float] = {}

        def kill() -> None:
            deadline = time.monotonic() + WATCHDOG / 2
            while loop.k == 0 and time.monotonic() < deadline:
                time.sleep(0.01)
            time.sleep(1.5)
            killed["at"] = time.monotonic()
            sim.kill()

        threading.Thread(target=kill, daemon=True).start()
        with pytest.raises(LiveRunFailed) as failure:
            loop.run()
        assert time.monotonic() - killed["at"] < 1.5
    assert failure.value.cycles > 0 and "Timeout" in str(failure.value)
    log = Log.load(failure.value.log_path)
    assert len(log.t) == failure.value.cycles
    assert log.metadata["completed"] is False
    assert np.all(np.diff(log.t) > 0)  # every cycle, in order, up to the fault
    # libfranka raised this thread to SCHED_FIFO 99 (as root): given back, or every later
    # process inherits it (a BLAS pool then spins forever on a 2-core machine).
    assert os.sched_getscheduler(0) == policy


def test_an_unreachable_host_is_refused_within_5_seconds() -> None:
    started = time.monotonic()
    with pytest.raises(RobotUnreachable, match="127.0.0.9"):
        FrankaConnection("127.0.0.9")
    assert time.monotonic() - started < 5.0
