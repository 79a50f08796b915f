"""``adaptive-interaction franka HOST``: the table task on a Franka over libfranka (or, with
``--sim``, on the simulated FR3 behind the same protocol): metrics, figures, the log, the
timing report and the figure of the cycle time."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from ..analysis.metrics import METRIC_UNITS, all_metrics
from ..simulation import Log
from .progress import progress_bar
from .run import _format, make_output_folder


def run_franka(
    host: str | None,
    out: Path,
    *,
    urdf: Path | None = None,
    force: float = 5.0,
    stiffness: float = 5000.0,
    duration: float | None = None,
    identify: bool = False,
    payload: float = 0.0,
    realtime: bool = False,
    show_progress: bool = True,
) -> dict[str, Any]:
    """Run the session (:func:`~adaptive_interaction.live.session.franka_session`), then
    write ``metrics.json`` (with ``timing``), Figs. 2–5, ``cycle_time.png`` beside the log."""
    from ..analysis.plots import save_figures
    from ..live.session import franka_session

    make_output_folder(out)
    where = "the simulated FR3 (franky-sim, started here)" if host is None else host
    print(f"franka: {where}; pressing {force:g} N, the log streams to {out / 'log'}", flush=True)
    bar, update = progress_bar("franka", show_progress)
    try:
        session = franka_session(
            host,
            out,
            urdf=urdf,
            desired_force=force,
            stiffness=stiffness,
            duration=duration,
            identify=identify,
            payload=payload,
            realtime=realtime,
            progress=update,
        )
    finally:
        bar.close()
    log = Log.load(session.result.log_path)
    metrics: dict[str, Any] = {"plant": "franka-sim" if session.simulated else "franka"}
    if session.simulated:
        metrics.update(all_metrics(log, session.scenario))
    else:  # no true force on a real robot: the estimate's metrics only
        metrics.update(
            {
                key: value
                for key, value in all_metrics(log, session.scenario).items()
                if "estimate" in key or "bound" in key or key in ("scenario", "robot")
            }
        )
    metrics["timing"] = session.result.timing.as_dict()
    save_figures(log, session.scenario, out)
    cycle_figure(session.result.log_path, out / "cycle_time.png")
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2, default=float) + "\n")
    for key, value in metrics.items():
        if key != "timing":
            print(f"  {key:33s} {_format(value)} {METRIC_UNITS.get(key, '')}".rstrip())
    print(f"  timing: {session.result.timing.summary()}")
    print(f"wrote {out / 'metrics.json'}, the log in {out / 'log'} and the figures in {out}")
    return metrics


def cycle_figure(log_folder: Path, path: Path) -> Path:
    """The step's compute time and the robot-time gap per cycle [ms], against robot time."""
    import matplotlib.pyplot as plt

    from ..simulation.log_stream import live_columns

    columns = live_columns(log_folder)
    time = np.asarray(columns["robot_time"]) - float(columns["robot_time"][0])
    figure, axis = plt.subplots(figsize=(8, 3.2))
    axis.plot(time, 1e3 * np.asarray(columns["gap"]), lw=0.6, label="robot-time gap")
    axis.plot(time, 1e3 * np.asarray(columns["compute_time"]), lw=0.6, label="step compute")
    axis.axhline(1.0, color="k", lw=0.5, ls=":")
    axis.set(xlabel="robot time [s]", ylabel="[ms]", title="Cycle time of the live loop")
    axis.legend(loc="upper right")
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)
    return path
