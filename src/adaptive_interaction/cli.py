"""Command line: ``adaptive-interaction run|scenarios|bench|sweep``.

User errors (unknown scenario, unwritable output folder, ...) print one line on stderr and
exit with status 2; no traceback.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

from tqdm import tqdm

from . import scenarios
from .analysis.metrics import METRIC_UNITS, all_metrics
from .errors import AdaptiveInteractionError, InvalidArgument
from .robot import load_robot
from .simulation import Log, Scenario, simulate
from .simulation.scenario_parts import PLANTS


def _progress_bar(label: str, enabled: bool) -> tuple[Any, Any]:
    # No bar into a redirected stream: a log file would get one line per refresh.
    enabled = enabled and sys.stderr.isatty()
    bar = tqdm(total=0, desc=label, unit="step", disable=not enabled, leave=False, file=sys.stderr)

    def update(done: int, total: int) -> None:
        if bar.total != total:
            bar.total = total
        bar.n = done
        bar.refresh()

    return bar, update


def _simulate(scenario: Scenario, show_progress: bool, monitor: Any = None) -> Log:
    bar, update = _progress_bar(scenario.name, show_progress)
    try:
        return simulate(scenario, progress=update, monitor=monitor)
    finally:
        bar.close()


def _format(value: object) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def user_robot_scenario(
    robot: str,
    tip_frame: str | None,
    *,
    lock: Sequence[str] = (),
    tip_offset: Sequence[float] | None = None,
    force: float | None = None,
    stiffness: float | None = None,
    duration: float | None = None,
) -> Scenario:
    """The contact task for a user's arm (a URDF path or a robot name), sized to it
    (:func:`~adaptive_interaction.scenarios.any_arm.arm_task`). The joints that do not move
    the tip are locked at their reference value; ``lock`` adds ``JOINT=VALUE`` locks."""
    arm = load_robot(
        robot,
        tip_frame=tip_frame,
        locked_joints=_lock_values(lock),
        lock_off_chain=True,
        tip_offset=tip_offset,
    )
    print(  # the search takes seconds (up to a minute on odd arms): say what runs
        f"{arm.name}: sizing the task (tip frame {arm.tip_frame!r}, {arm.nv} joint"
        f"{'' if arm.nv == 1 else 's'})...",
        file=sys.stderr,
        flush=True,
    )
    return scenarios.arm_task(
        arm,
        name=f"{arm.name}-task",
        desired_force=scenarios.TABLE_FORCE if force is None else force,
        stiffness=scenarios.TABLE_STIFFNESS if stiffness is None else stiffness,
        duration=duration,
    )


def _lock_values(locks: Sequence[str]) -> dict[str, float | None]:
    """``["JOINT=VALUE", ...]`` (``JOINT`` alone: its reference value) as a lock request."""
    request: dict[str, float | None] = {}
    for item in locks:
        name, _, value = item.partition("=")
        if name in request:
            raise InvalidArgument("--lock", f"each joint once ({name} is given twice)", item)
        try:
            request[name] = float(value) if value else None
        except ValueError:
            raise InvalidArgument("--lock", "JOINT=VALUE with a number [rad or m]", item) from None
    return request


def run(
    scenario: str | Scenario,
    out: Path,
    show_progress: bool = True,
    viz: bool = False,
    speed: float = 1.0,
    record: bool = False,
    plant: str | None = None,
) -> dict[str, Any]:
    """Run a scenario and its comparison variants; write figures, metrics and logs.

    ``plant`` (``"pinocchio"`` or ``"mujoco"``) overrides the scenario's engine, for the
    variants too; ``metrics.json`` records the engine as ``"plant"``. A two-phase run
    (with a free motion) also fits its free phase offline (``offline_identification`` in
    ``metrics.json``) and writes ``identified.urdf`` (+ ``.srdf``) next to the figures.
    """
    # Imported here: matplotlib is only needed by this command.
    from .analysis.plots import save_comparison, save_figures

    if isinstance(scenario, str):
        scenario = scenarios.get(scenario)
    if plant is not None:
        scenario = scenario.replace(plant=plant)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise AdaptiveInteractionError(f"--out: cannot create {out}: {error.strerror}") from error
    if viz:
        from .analysis.viz import SceneView, live_monitor

        view = SceneView(scenario.robot, scenario)
        print(f"meshcat viewer: {view.url}  (streaming at {speed:g}× real time)", flush=True)
        try:
            log = _simulate(scenario, show_progress, live_monitor(view, speed))
        finally:
            view.close()
    else:
        log = _simulate(scenario, show_progress)
    robot = scenario.robot
    metrics = {
        "plant": scenario.plant,
        "arm": {
            "name": robot.name,
            "tip_frame": robot.tip_frame,
            "locked_joints": robot.locked_joints,
        },
        **all_metrics(log, scenario),
    }
    print(f"{robot.name}: tip frame {robot.tip_frame!r}, locked joints {robot.locked_joints}")
    log.save(out / "log.npz")
    figures = save_figures(log, scenario, out)
    variants = scenarios.variants(scenario)
    if plant is not None:
        variants = {label: v.replace(plant=plant) for label, v in variants.items()}
    if variants:
        runs = {"this run": (log, scenario)}
        metrics["variants"] = {}
        for label, variant in variants.items():
            variant_log = _simulate(variant, show_progress)
            runs[label] = (variant_log, variant)
            metrics["variants"][label] = {
                "plant": variant.plant,
                **all_metrics(variant_log, variant),
            }
        figures.append(save_comparison(runs, out / "comparison_normal_force.png"))
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    print(f"{scenario.name}: {scenario.description}")
    for key, value in metrics.items():
        if key != "variants":
            print(f"  {key:33s} {_format(value)} {METRIC_UNITS.get(key, '')}".rstrip())
    for label, values in metrics.get("variants", {}).items():
        print(
            f"  [{label}] final normal force {values['final_normal_force']:.4g} N, "
            f"estimate {values['final_normal_estimate']:.4g} N"
        )
    print(f"wrote {out / 'metrics.json'}, {out / 'log.npz'} and {len(figures)} figures in {out}")
    if scenario.free_motion is not None:  # a two-phase run: the identified model, offline fit
        try:
            metrics["offline_identification"] = _identified_model(log, scenario, out)
        except AdaptiveInteractionError as error:  # e.g. too short a motion to fit
            print(f"no identified.urdf: {error}")
        else:
            (out / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    if record:  # last: the results are on disk before anything optional can fail
        from .analysis.viz import record as record_replay

        print(f"wrote {record_replay(log, scenario, out / 'replay.html')}")
    return metrics


def _identified_model(log: Log, scenario: Scenario, out: Path) -> dict[str, Any]:
    """Fit the free phase offline, write ``identified.urdf``; the online/offline numbers."""
    from .analysis.identification import offline_identification, write_identified_urdf

    fit, numbers = offline_identification(log, scenario)
    path, which = write_identified_urdf(log, scenario, out / "identified.urdf", fit)
    print(
        f"  held-out torque error: initial {numbers['initial_torque_error']:.4g} N m, online "
        f"{numbers['online_torque_error']:.4g}, offline {numbers['offline_torque_error']:.4g}"
    )
    print(f"wrote {path} (the {which} estimate) and {path.with_suffix('.srdf').name}")
    return {**numbers, "urdf": str(path), "urdf_estimate": which}


def _bench(arguments: Sequence[str]) -> int:
    """Run the source checkout's ``benchmarks/bench_step.py`` with ``arguments``.

    The benchmark harness is not part of the installed package (it would pull timing and
    baseline code into the library); it lives beside the tests in the repository.
    """
    script = _benchmark_script()
    if script is None:
        raise AdaptiveInteractionError(
            "bench: the benchmarks live in the source checkout (benchmarks/bench_step.py); "
            "run this command from the repository, or python benchmarks/bench_step.py"
        )
    print(f"bench: running {script}", file=sys.stderr)  # the checkout found, said
    return subprocess.call([sys.executable, str(script), *arguments])


def _benchmark_script() -> Path | None:
    """``benchmarks/bench_step.py`` in the working directory or above it, or beside an
    editable install."""
    candidates = [Path.cwd(), *Path.cwd().parents, Path(__file__).resolve().parents[2]]
    for folder in candidates:
        script = folder / "benchmarks" / "bench_step.py"
        if script.is_file():
            return script
    return None


def _sweep(
    scenario: str,
    runs: int,
    seed: int,
    safeguards: bool,
    workers: int | None,
    out: Path,
    show_progress: bool,
    stress: bool = False,
    plant: str = "pinocchio",
) -> int:
    from .analysis.sweep import sweep

    if runs < 1:
        raise InvalidArgument("--runs", "an integer >= 1", runs)
    if seed < 0:
        raise InvalidArgument("--seed", "an integer >= 0", seed)
    if workers is not None and workers < 1:
        raise InvalidArgument("--workers", "an integer >= 1", workers)
    scenarios.get(scenario)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise AdaptiveInteractionError(f"--out: cannot create {out}: {error.strerror}") from error
    bar = tqdm(
        total=runs,
        desc=f"sweep {scenario}",
        unit="run",
        disable=not (show_progress and sys.stderr.isatty()),
        file=sys.stderr,
    )

    def update(done: int, total: int) -> None:
        bar.n = done
        bar.refresh()

    try:
        result = sweep(
            scenario,
            runs,
            seed,
            safeguards=safeguards,
            max_workers=workers,
            progress=update,
            stress=stress,
            plant=plant,
        )
    finally:
        bar.close()
    label = ("safeguards" if safeguards else "no-safeguards") + ("-stress" if stress else "")
    label += "" if plant == "pinocchio" else f"-{plant}"
    path = result.save(out / f"sweep-{scenario}-{label}.json")
    table = result.table()
    (out / f"sweep-{scenario}-{label}.md").write_text(table + "\n")
    print(table)
    print(f"wrote {path}")
    return 0


class _OneLineParser(argparse.ArgumentParser):
    """Usage errors as one line on stderr, exit 2, like the library's own user errors."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"adaptive-interaction: error: {message} (see --help)\n")


def _add_robot_options(run_parser: argparse.ArgumentParser) -> None:
    """``run --robot`` and the options that size its task."""
    run_parser.add_argument(
        "--robot",
        help="your arm: a URDF path (or a robot name); runs "
        "the default table task on it instead of SCENARIO",
    )
    run_parser.add_argument(
        "--tip-frame", help="tool frame of --robot (default: the tool frame at its moving end)"
    )
    run_parser.add_argument(
        "--tip-offset",
        nargs=3,
        type=float,
        metavar=("X", "Y", "Z"),
        help="with --robot: the contact point in the tip frame's axes [m]",
    )
    run_parser.add_argument(
        "--lock",
        action="append",
        default=[],
        metavar="JOINT=VALUE",
        help="with --robot: fix a joint at VALUE [rad or m] (repeatable)",
    )
    run_parser.add_argument("--force", type=float, help="with --robot: set force [N] (5)")
    run_parser.add_argument(
        "--stiffness", type=float, help="with --robot: surface stiffness [N/m] (5000)"
    )
    run_parser.add_argument("--duration", type=float, help="with --robot: contact task [s] (7.5)")


def _build_parser() -> argparse.ArgumentParser:
    parser = _OneLineParser(
        prog="adaptive-interaction",
        description="Sensorless force/position control: adaptive interaction control with "
        "contact-force estimation (Slotine-Li + wrench estimation + outer force loop).",
    )
    commands = parser.add_subparsers(dest="command", required=True)
    run_parser = commands.add_parser("run", help="run a scenario: figures, metrics.json, log")
    run_parser.add_argument(
        "scenario",
        nargs="?",
        default=None,
        help="scenario name (default: paper); see 'scenarios'",
    )
    run_parser.add_argument(
        "--out", type=Path, default=None, help="output folder (default: out/<scenario>)"
    )
    run_parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    _add_robot_options(run_parser)
    _add_plant_option(run_parser, None)
    run_parser.add_argument(
        "--viz",
        action="store_true",
        help="stream the run to a meshcat viewer on 127.0.0.1 (prints its URL)",
    )
    run_parser.add_argument(
        "--speed", type=float, default=1.0, help="with --viz: playback speed relative to real time"
    )
    run_parser.add_argument(
        "--record",
        action="store_true",
        help="write replay.html: an offline meshcat replay of the run",
    )
    commands.add_parser("scenarios", help="list the registered scenarios")
    commands.add_parser(
        "bench",
        help="time the control step against Pinocchio's primitives (source checkout; "
        "the arguments go to benchmarks/bench_step.py, see its --help)",
        add_help=False,
    )
    sweep_parser = commands.add_parser(
        "sweep", help="robustness campaign: N randomised variants (faults, model errors, gains)"
    )
    sweep_parser.add_argument("scenario", help="scenario name; see 'scenarios'")
    sweep_parser.add_argument("--runs", type=int, default=200, help="number of variants")
    sweep_parser.add_argument("--seed", type=int, default=0, help="campaign seed")
    sweep_parser.add_argument(
        "--no-safeguards", action="store_true", help="the paper's laws as printed"
    )
    sweep_parser.add_argument("--workers", type=int, help="processes (default: CPU count)")
    sweep_parser.add_argument(
        "--stress", action="store_true", help="wide perturbation ranges (where the laws break)"
    )
    sweep_parser.add_argument(
        "--out", type=Path, default=Path("out"), help="output folder (default: out)"
    )
    sweep_parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    _add_plant_option(sweep_parser, "pinocchio")
    return parser


def _add_plant_option(parser: argparse.ArgumentParser, default: str | None) -> None:
    parser.add_argument(
        "--plant",
        choices=PLANTS,
        default=default,
        help="simulation engine: pinocchio (built-in) or mujoco (the [mujoco] extra); "
        + ("default: the scenario's" if default is None else f"default: {default}"),
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``adaptive-interaction`` command."""
    # A library warning (e.g. mimic joints locked) on one line, as the errors are.
    previous, warnings.formatwarning = warnings.formatwarning, _one_line_warning
    try:
        return _main(list(sys.argv[1:] if argv is None else argv))
    finally:
        warnings.formatwarning = previous


def _main(arguments: list[str]) -> int:
    if arguments[:1] == ["bench"]:
        try:
            return _bench(arguments[1:])
        except AdaptiveInteractionError as error:
            return _user_error(error)
    args = _build_parser().parse_args(arguments)
    try:
        if args.command == "scenarios":
            for name, description in scenarios.describe().items():
                print(f"{name:28s} {description}")
            return 0
        if args.command == "sweep":
            return _sweep(
                args.scenario,
                args.runs,
                args.seed,
                not args.no_safeguards,
                args.workers,
                args.out,
                not args.no_progress,
                args.stress,
                args.plant,
            )
        for option in ("tip_frame", "tip_offset", "force", "stiffness", "duration", "lock"):
            if getattr(args, option) not in (None, []) and args.robot is None:
                flag = "--" + option.replace("_", "-")
                raise InvalidArgument(flag, "to go with --robot", "no --robot")
        if args.robot is not None and args.scenario is not None:
            raise InvalidArgument(
                "--robot",
                "no SCENARIO with it (--robot runs the contact task sized to your arm)",
                f"--robot {args.robot} and {args.scenario}",
            )
        target: str | Scenario = "paper" if args.scenario is None else args.scenario
        if args.robot is not None:
            target = user_robot_scenario(
                args.robot,
                args.tip_frame,
                lock=args.lock,
                tip_offset=args.tip_offset,
                force=args.force,
                stiffness=args.stiffness,
                duration=args.duration,
            )
        name = target if isinstance(target, str) else target.name
        out = args.out if args.out is not None else Path("out") / name
        if not args.speed > 0:
            raise InvalidArgument("--speed", "a number > 0", args.speed)
        if args.speed != 1.0 and not args.viz:
            raise InvalidArgument(
                "--speed", "--viz with it (it sets the live playback)", "no --viz"
            )
        run(
            target,
            out,
            show_progress=not args.no_progress,
            viz=args.viz,
            speed=args.speed,
            record=args.record,
            plant=args.plant,
        )
        return 0
    except AdaptiveInteractionError as error:
        return _user_error(error)


def _one_line_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    line: str | None = None,
) -> str:
    return f"adaptive-interaction: warning: {message}\n"


def _user_error(error: AdaptiveInteractionError) -> int:
    """One line on stderr, exit status 2."""
    print(f"adaptive-interaction: error: {error}", file=sys.stderr)
    return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
