"""The presses of docs/robot.md: ``franka --sim`` at 5, 10 and 20 N, and their timing.

Runs each press on the simulated FR3 (franky-sim in a child process), writes the runs to
``OUT_DIR/<force>N`` and prints the two Markdown tables of docs/robot.md: the hold's true
force, the tared estimate against it and the stiction bound, the joints' error; the step's
compute time and the robot's missed cycles. Needs the ``[franka]`` extra.

    python docs/scripts/franka_presses.py [OUT_DIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from adaptive_interaction.live.session import franka_session
from adaptive_interaction.simulation import Log

FORCES = (5.0, 10.0, 20.0)
#: The guess of the table's stiffness the task's gains are sized on [N/m].
STIFFNESS = 20000.0
#: The hold: the last seconds of the run [s].
HOLD = 2.0


def press(force: float, out: Path) -> tuple[str, str]:
    """One press; its row in each table."""
    session = franka_session(None, out, desired_force=force, stiffness=STIFFNESS)
    log = Log.load(session.result.log_path)
    hold = log.t > log.t[-1] - HOLD
    normal = np.asarray(log.metadata["contact_normal"])
    tare = np.asarray(log.metadata["tare"][:3])
    true = log.h[hold, :3] @ normal
    estimate = (log.h_hat[hold, :3] - tare) @ normal
    bound = log.h_bound[hold, :3] @ np.abs(normal)
    joints = np.abs(log.q[hold] - log.q_d[hold]).max()
    inside = np.all(np.abs(estimate - true) <= bound + 0.01 * force)
    force_row = (
        f"| {force:g} N | {true.mean():.3f} N | {100 * (true.mean() - force) / force:+.2f} % "
        f"| {estimate.mean():.3f} N | {np.abs(estimate - true).max():.3f} N "
        f"| {bound.min():.2f} N | {'yes' if inside else 'no'} | {joints:.1e} rad |"
    )
    timing = session.result.timing
    timing_row = (
        f"| {force:g} N | {1e6 * timing.compute_p50:.0f} µs | {1e6 * timing.compute_p99:.0f} µs "
        f"| {1e6 * timing.compute_p999:.0f} µs | {1e6 * timing.compute_max:.0f} µs "
        f"| {timing.missed} in {timing.cycles + timing.missed} "
        f"| {timing.lag_p50:g}, {timing.lag_max:g} cycles |"
    )
    return force_row, timing_row


if __name__ == "__main__":
    root = Path(sys.argv[1] if len(sys.argv) > 1 else "out/franka-presses")
    rows = [press(force, root / f"{force:g}N") for force in FORCES]
    print(
        "| set point | true force | error | tared estimate | max \\|ĥ − h\\| | stiction bound "
        "| inside bound + 1 % | joints' max error |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    print("\n".join(row for row, _ in rows))
    print()
    print("| set point | p50 | p99 | p99.9 | max | missed cycles | command lag (p50, max) |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    print("\n".join(row for _, row in rows))
