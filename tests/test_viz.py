"""meshcat views: the offline replay in a real browser, and the live server."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import urllib.request
from pathlib import Path
from urllib.parse import urlparse

import matplotlib.image
import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.analysis import scene_legend, viz
from adaptive_interaction.cli import main

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
REQUIRED = os.environ.get("ADAPTIVE_INTERACTION_REQUIRE_BROWSER") == "1"


def screenshot(page: Path, out: Path, virtual_ms: int) -> str:
    """Render ``page`` headless (software WebGL) after ``virtual_ms``; return its log."""
    if CHROMIUM is None:
        if REQUIRED:
            pytest.fail("chromium is required (ADAPTIVE_INTERACTION_REQUIRE_BROWSER=1)")
        pytest.skip("chromium is not installed (apt-get install chromium)")
    # Headless Chromium now and then hangs before it writes the shot (seen once in a CI run
    # on a loaded machine: no output for 120 s); a hung process is retried once, afresh.
    for attempt in range(2):
        profile = out.with_suffix(f".profile{attempt}")
        try:
            result = _chromium(profile, out, virtual_ms, page)
            break
        except subprocess.TimeoutExpired:
            if attempt == 1:
                raise
    assert out.is_file(), result.stderr[-2000:]
    return result.stderr


def _chromium(
    profile: Path, out: Path, virtual_ms: int, page: Path
) -> subprocess.CompletedProcess[str]:
    assert CHROMIUM is not None
    return subprocess.run(
        [
            CHROMIUM,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--use-gl=swiftshader",
            "--enable-unsafe-swiftshader",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            f"--user-data-dir={profile}",
            "--window-size=800,600",
            f"--virtual-time-budget={virtual_ms}",
            "--enable-logging=stderr",
            "--v=0",
            f"--screenshot={out}",
            page.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


def colour_pixels(image: np.ndarray, rgb: tuple[float, float, float], tol: float = 0.2) -> int:
    return int(np.sum(np.all(np.abs(image[..., :3] - np.array(rgb)) < tol, axis=-1)))


def changed_pixels(first: np.ndarray, second: np.ndarray) -> int:
    """Pixels whose colour differs by more than 0.3 (summed over the channels)."""
    return int(np.sum(np.abs(first - second).sum(axis=-1) > 0.3))


#: The legend's box at the page's top left, (rows, columns) [px] of the 800x600 shot,
#: with a margin (it is about 110 px by 190 px).
LEGEND_BOX = (170, 280)
#: Virtual time budgets of the late screenshot [ms], tried in turn (the early one: 1500).
LATE_BUDGETS = (4500, 9000, 18000)
#: Changed pixels that show the arm moved: the links sweep a few thousand between the
#: shots; an idle page changes by antialiasing noise (14 seen).
MOVED_PIXELS = 500


@pytest.fixture(scope="module")
def paper_log():
    scenario = ai.scenarios.get("paper")
    return scenario, ai.simulate(scenario)


@pytest.mark.slow
def test_replay_renders_robot_and_forces_in_a_real_browser(paper_log, tmp_path):
    scenario, log = paper_log
    # From 1.5 s on the tip is in contact, so both arrows are drawn at any animation time
    # (the page's load time eats an unknown part of the virtual time budget).
    page = viz.record(log.slice(log.t >= 1.5), scenario, tmp_path / "replay.html")
    html = page.read_text()
    legend = html.split('id="replay-legend"', 1)[1].split("</body>", 1)[0]
    for colour, meaning in (
        (scene_legend.TRUE_FORCE_COLOR, "true contact force"),
        (scene_legend.ESTIMATED_FORCE_COLOR, "estimated force"),
        (scene_legend.PHASE_COLORS["contact"], "tip: contact phase"),
    ):
        assert f"#{colour:06x}" in legend and meaning in legend
    assert "<script" in html and "http://" not in html.split("<script", 1)[1][:200]
    early_log = screenshot(page, tmp_path / "early.png", 1500)
    early = matplotlib.image.imread(tmp_path / "early.png")
    # The page's load eats an unknown part of the virtual time budget (more on a loaded
    # machine), so the late shot is retaken with a longer budget until the arm has moved:
    # a page that does not animate stays equal to the early shot on every try and fails.
    for budget in LATE_BUDGETS:
        late_log = screenshot(page, tmp_path / "late.png", budget)
        late = matplotlib.image.imread(tmp_path / "late.png")
        if changed_pixels(early, late) > MOVED_PIXELS:
            break
    for image in (early, late):
        # The legend's box (top left, fixed) holds a swatch of each colour: blanked, so
        # that the counts below see the scene alone.
        image[: LEGEND_BOX[0], : LEGEND_BOX[1]] = 0.0
        # The robot's white links, the red true-force and yellow estimated-force arrows
        # (0.8 N drawn 10 cm long) are all on screen; 30 pixels is a few percent of each.
        assert colour_pixels(image, (1.0, 1.0, 1.0), 0.1) > 500
        assert colour_pixels(image, (0.87, 0.13, 0.13)) > 30
        assert colour_pixels(image, (1.0, 0.8, 0.0)) > 30
    # The animation plays: the arm slides along the surface between the two times.
    assert changed_pixels(early, late) > MOVED_PIXELS
    for text in (early_log, late_log):
        assert "Uncaught" not in text


def test_the_javascript_error_check_can_fail(tmp_path):
    page = tmp_path / "bad.html"
    page.write_text("<html><body><script>throw new Error('boom')</script></body></html>")
    assert "Uncaught Error: boom" in screenshot(page, tmp_path / "bad.png", 500)


def port_open(url: str) -> bool:
    parsed = urlparse(url)
    with socket.socket() as sock:
        sock.settimeout(1.0)
        return sock.connect_ex((parsed.hostname, parsed.port)) == 0


def test_live_server_serves_the_viewer_accepts_updates_and_shuts_down(paper_log):
    scenario, log = paper_log
    view = viz.SceneView(scenario.robot, scenario, rate=30.0)
    try:
        assert urlparse(view.url).hostname == "127.0.0.1"
        page = urllib.request.urlopen(view.url, timeout=10).read().decode()
        assert "meshcat" in page.lower()
        assert view.update(log.q[3000], log.h[3000], log.h_hat[3000], "contact", force=True)
        # Throttled: an immediate second call does not redraw (cheap beside a 1 kHz loop).
        assert not view.update(log.q[3001], log.h[3001], log.h_hat[3001], "contact")
        process = view.viewer.window.server_proc
    finally:
        view.close()
    assert process.poll() is not None  # the server process is gone
    assert not port_open(view.url)


def test_cli_viz_streams_and_record_writes_replay(tmp_path, capsys):
    out = tmp_path / "run"
    assert (
        main(
            [
                "run",
                "paper",
                "--viz",
                "--speed",
                "100",
                "--record",
                "--out",
                str(out),
                "--no-progress",
            ]
        )
        == 0
    )
    printed = capsys.readouterr().out
    assert "meshcat viewer: http://127.0.0.1:" in printed
    assert (out / "replay.html").stat().st_size > 100_000
    assert main(["run", "paper", "--speed", "0", "--no-progress", "--out", str(out)]) == 2


def test_show_replays_every_row_into_the_view_and_draws_the_last(paper_log):
    """``show`` feeds each logged row to the view in order (pacing aside) and forces the
    redraw of the last one; a stand-in view records the calls (no server)."""
    scenario, log = paper_log
    rows = np.zeros(len(log.t), dtype=bool)
    rows[:12] = True
    short = log.slice(rows)

    class Recorder:
        def __init__(self) -> None:
            self.calls: list[tuple[np.ndarray, np.ndarray, np.ndarray, str, bool]] = []

        def update(self, q, h, h_hat, phase, force=False):  # the SceneView.update signature
            self.calls.append((q, h, h_hat, phase, force))
            return True

    view = Recorder()
    assert viz.show(short, scenario, speed=1e3, view=view) is view  # type: ignore[arg-type]
    assert len(view.calls) == 12
    assert [call[4] for call in view.calls] == [False] * 11 + [True]
    for k, (q, h, h_hat, phase, _) in enumerate(view.calls):
        np.testing.assert_array_equal(q, short.q[k])
        np.testing.assert_array_equal(h, short.h[k])
        np.testing.assert_array_equal(h_hat, short.h_hat[k])
        assert phase == str(short.phase[k])
    with pytest.raises(ai.InvalidArgument, match="^speed: "):
        viz.show(short, scenario, speed=0.0, view=view)  # type: ignore[arg-type]


def test_the_view_checks_what_it_is_given(paper_log, tmp_path, capsys):
    """A wrong shape, NaN, an unknown phase and an update to a closed view are each a
    typed error naming the argument (not Pinocchio's C++ check, a drawing, or an update
    accepted), and a log of another robot is refused before a server starts."""
    scenario, log = paper_log
    view = viz.SceneView(scenario.robot, scenario)
    try:
        with pytest.raises(
            ai.errors.InvalidArgument, match=r"q: expected a vector of shape \(2,\)"
        ):
            view.update(np.zeros(3))
        with pytest.raises(ai.errors.NonFiniteValue, match="q"):
            view.update(np.array([np.nan, 0.0]))
        with pytest.raises(ai.errors.InvalidArgument, match="h_hat"):
            view.update(log.q[0], h_hat=np.zeros(3))
        with pytest.raises(ai.errors.InvalidArgument, match="phase: expected one of"):
            view.update(log.q[0], phase="bogus")
        assert view.update(log.q[0], log.h[0], log.h_hat[0], "contact", force=True)
    finally:
        view.close()
    view.close()  # twice is harmless
    with pytest.raises(ai.errors.AdaptiveInteractionError, match="closed"):
        view.update(log.q[0], force=True)
    ur5 = ai.scenarios.get("ur5-table")
    with pytest.raises(ai.errors.InvalidArgument, match=r"log: expected a run of ur5"):
        viz.record(log, ur5, tmp_path / "replay.html")
    blocker = tmp_path / "a-file"
    blocker.write_text("")  # a file where the folder should be
    with pytest.raises(ai.errors.InvalidArgument, match="path: expected a file in a folder"):
        viz.record(log.slice(log.t >= 5.9), scenario, blocker / "replay.html")
    with pytest.raises(ai.errors.InvalidArgument, match="path: expected a writable file"):
        viz.record(log.slice(log.t >= 5.9), scenario, tmp_path)  # a folder, not a file
    capsys.readouterr()
    # A missing folder is created (as Log.save and write_urdf do): the replay is not lost.
    viz.record(log.slice(log.t >= 5.9), scenario, tmp_path / "missing" / "replay.html")
    assert (tmp_path / "missing" / "replay.html").stat().st_size > 0
    # The temporary server's URL is dead once record returns: not printed.
    assert "http" not in capsys.readouterr().out


def test_a_missing_mesh_draws_a_stick_figure_with_a_warning(tmp_path):
    """A URDF whose one mesh file is missing still loads for the dynamics; the viewer
    (checked by ``run --record`` before the run) warns, names the file and draws the
    stick figure instead of failing after the run."""
    from adaptive_interaction.robot.registry import resolve

    source = resolve("ur5", None)[1]
    text = source.read_text().replace("package://example-robot-data/robots", str(source.parents[2]))
    text = text.replace("meshes/ur5/visual/base.dae", "meshes/ur5/visual/NOPE.dae", 1)
    assert "NOPE.dae" in text
    path = tmp_path / "ur5_nope.urdf"
    path.write_text(text)
    robot = ai.load_robot(path)
    with pytest.raises(ai.errors.MeshesMissing, match="NOPE.dae"):
        ai.load_robot(path, load_visuals=True)
    with pytest.warns(ai.errors.StickFigureDrawn, match="stick figure.*NOPE.dae"):
        drawn = viz.drawable(robot)
    assert drawn.visual_model is not None and drawn.visual_model.ngeoms >= robot.nv
    assert ai.load_robot("ur5", load_visuals=True).visual_model.ngeoms > 0  # the real meshes
