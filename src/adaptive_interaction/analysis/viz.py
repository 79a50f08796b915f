"""meshcat views of a run: live in a browser, or as a self-contained replay file.

:class:`SceneView` (:mod:`.scene_view`) is the scene; :func:`show` replays a logged run
live, :func:`record` writes an HTML file that replays the whole run offline, and
:func:`live_monitor` streams a running simulation. :func:`drawable` (:mod:`.drawable`)
says what the replay will draw of a robot. Everything runs headless: the meshcat server
binds to 127.0.0.1 and nothing opens a window.
"""

from __future__ import annotations

import contextlib
import io
import time
from pathlib import Path
from typing import Any

import numpy as np

from .._validation import FloatArray, output_file, positive_scalar
from ..errors import InvalidArgument
from ..robot import Robot
from ..simulation import Log, Scenario
from .drawable import drawable
from .scene_legend import with_legend
from .scene_view import SceneView

__all__ = ["SceneView", "drawable", "live_monitor", "record", "show"]


def show(
    log: Log, scenario: Scenario, speed: float = 1.0, view: SceneView | None = None
) -> SceneView:
    """Replay a logged run live in a meshcat server, at ``speed`` times real time.

    Returns the view (its :attr:`SceneView.url` is where to look); close it when done.
    """
    speed = positive_scalar("speed", speed)
    view = SceneView(scenario.robot, scenario) if view is None else view
    start = time.perf_counter()
    for k in range(len(log.t)):
        lag = log.t[k] / speed - (time.perf_counter() - start)
        if lag > 0:
            time.sleep(lag)
        view.update(log.q[k], log.h[k], log.h_hat[k], str(log.phase[k]), force=k == len(log.t) - 1)
    return view


def record(
    log: Log, scenario: Scenario, path: str | Path, fps: float = 30.0, robot: Robot | None = None
) -> Path:
    """Write ``path``: a self-contained HTML replay of the run (opens offline, no server),
    with a legend of its colours.

    A temporary meshcat server on 127.0.0.1 assembles the scene and is stopped afterwards.
    ``robot``: the arm as drawn (:func:`drawable`, e.g. checked before the run); default
    ``scenario.robot``.
    """
    path = output_file("path", path)
    nq = scenario.robot.model.nq
    if np.shape(log.q)[1:] != (nq,):
        raise InvalidArgument(
            "log", f"a run of {scenario.robot.name} (q of shape (T, {nq}))", np.shape(log.q)
        )
    # The temporary server's "open the visualizer at URL" line is not for the user: the
    # server is gone when this returns.
    drawn = scenario.robot if robot is None else robot
    with contextlib.redirect_stdout(io.StringIO()), SceneView(drawn, scenario) as view:
        view.update(log.q[0], log.h[0], log.h_hat[0], str(log.phase[0]), force=True)
        view.animate(log, fps=fps)
        html = with_legend(view.viewer.static_html(), view.force_scale)
    try:
        path.write_text(html)
    except OSError as error:
        raise InvalidArgument("path", "a writable file", f"{path}: {error.strerror}") from error
    return path


def live_monitor(view: SceneView, speed: float = 1.0) -> Any:
    """A :func:`~adaptive_interaction.simulation.simulate` monitor that streams the run to
    ``view``, paced to ``speed`` times real time."""
    speed = positive_scalar("speed", speed)
    start = [time.perf_counter()]

    def monitor(t: float, q: FloatArray, h: FloatArray, h_hat: FloatArray, phase: str) -> None:
        lag = t / speed - (time.perf_counter() - start[0])
        if lag > 0:
            time.sleep(lag)
        view.update(q, h, h_hat, phase)

    return monitor
