"""A long hold on the simulated FR3: the client's memory while the log streams to disk.

Presses 10 N for ``DURATION`` seconds of robot time (default 600) and samples the client
process's resident memory every 10 s from ``/proc/self/status``; prints the first and
last samples, their difference and the log's size on disk. Needs the ``[franka]`` extra.

    python docs/scripts/franka_long_hold.py [DURATION] [OUT_DIR]
"""

from __future__ import annotations

import sys
import threading
import time
from pathlib import Path

from adaptive_interaction.live.session import franka_session
from adaptive_interaction.simulation.log_stream import ROWS


def resident_memory() -> float:
    """This process's resident memory [MB] (Linux)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return float(line.split()[1]) / 1024.0
    return float("nan")


if __name__ == "__main__":
    duration = float(sys.argv[1]) if len(sys.argv) > 1 else 600.0
    out = Path(sys.argv[2] if len(sys.argv) > 2 else "out/franka-long-hold")
    samples: list[tuple[float, float]] = []
    done = threading.Event()

    def sample() -> None:
        start = time.monotonic()
        while not done.wait(10.0):
            samples.append((time.monotonic() - start, resident_memory()))

    threading.Thread(target=sample, daemon=True).start()
    session = franka_session(None, out, desired_force=10.0, stiffness=20000.0, duration=duration)
    done.set()
    timing = session.result.timing
    print(f"{timing.cycles} cycles; {timing.summary()}")
    if len(samples) > 2:
        (t0, first), (t1, last) = samples[1], samples[-1]  # the first after the start-up
        peak = max(memory for _, memory in samples[1:])
        print(f"resident memory: {first:.1f} MB at {t0:.0f} s, {last:.1f} MB at {t1:.0f} s "
              f"({last - first:+.1f} MB), peak {peak:.1f} MB")  # fmt: skip
    size = (session.result.log_path / ROWS).stat().st_size
    print(f"log on disk: {size / 2**20:.0f} MB")
