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


def resident_memory() -> tuple[float, float]:
    """This process's resident memory [MB] (Linux): anonymous (what the process holds) and
    file-backed (pages of mapped files, such as the memory-mapped log: the kernel's cache,
    reclaimable)."""
    fields = {}
    for line in Path("/proc/self/status").read_text().splitlines():
        key, _, value = line.partition(":")
        if key in ("RssAnon", "RssFile"):
            fields[key] = float(value.split()[0]) / 1024.0
    return fields.get("RssAnon", float("nan")), fields.get("RssFile", float("nan"))


if __name__ == "__main__":
    duration = float(sys.argv[1]) if len(sys.argv) > 1 else 600.0
    out = Path(sys.argv[2] if len(sys.argv) > 2 else "out/franka-long-hold")
    samples: list[tuple[float, float, float]] = []
    done = threading.Event()

    def sample() -> None:
        start = time.monotonic()
        while not done.wait(10.0):
            samples.append((time.monotonic() - start, *resident_memory()))

    threading.Thread(target=sample, daemon=True).start()
    session = franka_session(None, out, desired_force=10.0, stiffness=20000.0, duration=duration)
    done.set()
    timing = session.result.timing
    print(timing.summary())
    # The loop's samples: from the first after start-up to the last before its end (the
    # run's post-processing then maps the whole log, which shows as file-backed memory).
    loop = [row for row in samples[1:] if row[0] <= samples[1][0] + duration]
    if len(loop) > 2:
        (t0, anon0, file0), (t1, anon1, file1) = loop[0], loop[-1]
        peak = max(anon for _, anon, _ in loop)
        print(f"anonymous memory: {anon0:.1f} MB at {t0:.0f} s, {anon1:.1f} MB at {t1:.0f} s "
              f"({anon1 - anon0:+.1f} MB), peak {peak:.1f} MB; file-backed {file0:.1f} -> "
              f"{file1:.1f} MB")  # fmt: skip
    size = (session.result.log_path / ROWS).stat().st_size
    print(f"log on disk: {size / 2**20:.0f} MB")
