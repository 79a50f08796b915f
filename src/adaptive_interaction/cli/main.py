"""The entry point: subcommand dispatch; user errors and warnings as one line."""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path

from .. import scenarios
from ..errors import AdaptiveInteractionError, InvalidArgument
from ..simulation import DriveError, Scenario
from .arm import ArmOptions, excitation_limits, user_robot_scenario
from .bench import run_bench
from .franka import run_franka
from .parser import build_parser
from .run import make_output_folder, run
from .sweep import check_sweep_numbers, run_sweep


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
            return run_bench(arguments[1:])
        except AdaptiveInteractionError as error:
            return _user_error(error)
    args = build_parser().parse_args(arguments)
    try:
        if args.command == "scenarios":
            print("\n".join(f"{n:28s} {d}" for n, d in scenarios.describe().items()))
            return 0
        if args.command == "franka":
            return _franka(args)
        if args.command == "sweep":
            check_sweep_numbers(args.runs, args.seed, args.workers, args.drive_error)
            return run_sweep(
                _target(args, default=None, show_progress=not args.no_progress),
                args.runs,
                args.seed,
                not args.no_safeguards,
                args.workers,
                args.out,
                not args.no_progress,
                args.stress,
                args.plant,
                args.drive_error,
            )
        return _run(args)
    except AdaptiveInteractionError as error:
        return _user_error(error, args.command)


#: ``--robot``'s options (their ``argparse`` names), refused without it.
ROBOT_OPTIONS = (
    "tip_frame",
    "tip_offset",
    "force",
    "stiffness",
    "duration",
    "lock",
    "payload",
    "payload_center",
    "mass_scale",
    "identify",
    "identify_duration",
    "identify_limits",
)


def _target(args: argparse.Namespace, default: str | None, show_progress: bool) -> str | Scenario:
    """The scenario name, or ``--robot``'s task (its options checked first: the sizing
    and the motion's design take seconds to minutes)."""
    _check_arm_options(args)
    if args.robot is None:
        name: str | None = default if args.scenario is None else args.scenario
        if name is None:
            raise InvalidArgument("scenario", "a scenario name, or --robot PATH", "neither")
        return name
    return user_robot_scenario(ArmOptions.of(args), show_progress)


def _check_arm_options(args: argparse.Namespace) -> None:
    """``--robot``'s options: each refused by its flag without ``--robot``, or without the
    identification it sets up, or with a value out of range."""
    for option in ROBOT_OPTIONS:
        if getattr(args, option) not in (None, []) and args.robot is None:
            raise InvalidArgument(_flag(option), "to go with --robot", "no --robot")
    if args.robot is not None and args.scenario is not None:
        raise InvalidArgument(
            "--robot",
            "no SCENARIO with it (--robot runs the contact task sized to your arm)",
            f"--robot {args.robot} and {args.scenario}",
        )
    if args.payload_center is not None:
        if not args.payload:
            got = "no --payload" if args.payload is None else f"--payload {args.payload:g}"
            raise InvalidArgument("--payload-com", "to go with a --payload > 0", got)
        if not all(math.isfinite(v) for v in args.payload_center):
            raise InvalidArgument("--payload-com", "three finite numbers [m]", args.payload_center)
    for flag, value, allow_zero in (
        ("--payload", args.payload, True),
        ("--mass-scale", args.mass_scale, False),
        ("--identify-duration", args.identify_duration, False),
    ):
        if value is not None and not (0 < value < math.inf or (allow_zero and value == 0)):
            raise InvalidArgument(flag, f"a finite number {'>=' if allow_zero else '>'} 0", value)
    wrong = bool(args.payload) or args.mass_scale not in (None, 1.0)
    if args.robot is not None and not (wrong if args.identify is None else args.identify):
        for option in ("identify_duration", "identify_limits"):
            if getattr(args, option) not in (None, []):
                expected = "an identification (--identify, --payload or --mass-scale) with it"
                got = "--no-identify" if args.identify is False else "none"
                raise InvalidArgument(_flag(option), expected, got)
    excitation_limits(args.identify_limits)


def _flag(option: str) -> str:
    """The command-line flag of an ``argparse`` destination."""
    renamed = {"payload_center": "payload-com", "identify_limits": "identify-limit"}
    return "--" + renamed.get(option, option.replace("_", "-"))


def _run(args: argparse.Namespace) -> int:
    """``run``: the options checked, the scenario (or ``--robot``'s task) built, run."""
    _check_run_numbers(args)  # before the task's sizing, which takes seconds
    target = _target(args, default="paper", show_progress=not args.no_progress)
    target = _with_drives(target, args.drive_error, args.torque_accuracy)
    name = target if isinstance(target, str) else target.name
    out = args.out if args.out is not None else Path("out") / name
    run(
        target,
        out,
        show_progress=not args.no_progress,
        viz=args.viz,
        speed=1.0 if args.speed is None else args.speed,
        record=args.record,
        plant=args.plant,
    )
    return 0


def _franka(args: argparse.Namespace) -> int:
    """``franka``: a host xor ``--sim``; the task's numbers > 0; then the session."""
    if args.sim == (args.host is not None):
        raise InvalidArgument(
            "host", "a robot's address, or --sim (not both)", args.host if args.sim else "neither"
        )
    if args.payload and not args.sim:
        raise InvalidArgument("--payload", "to go with --sim", f"--payload {args.payload}")
    if args.realtime and args.sim:
        raise InvalidArgument(
            "--realtime", "a robot's host (the simulator is not real-time)", "--sim"
        )
    for flag in ("force", "stiffness", "duration"):
        value = getattr(args, flag)
        if value is not None and not (math.isfinite(value) and value > 0):
            raise InvalidArgument(f"--{flag}", "a number > 0", value)
    run_franka(
        None if args.sim else args.host,
        args.out,
        urdf=args.urdf,
        force=args.force,
        stiffness=args.stiffness,
        duration=args.duration,
        identify=args.identify,
        payload=args.payload,
        realtime=args.realtime,
        show_progress=not args.no_progress,
    )
    return 0


def _with_drives(
    target: str | Scenario, drive_error: str | None, torque_accuracy: float | None
) -> str | Scenario:
    """``target`` with ``--drive-error`` as the plant's :class:`DriveError` and
    ``--torque-accuracy`` as the stated accuracy (unchanged without them)."""
    if drive_error is None and torque_accuracy is None:
        return target
    scenario = scenarios.get(target) if isinstance(target, str) else target
    if torque_accuracy is not None:
        scenario = scenario.replace(torque_accuracy=torque_accuracy)
    if drive_error is not None:
        values = _drive_values(drive_error)
        nv = scenario.robot.nv
        if len(values) == 1:
            drives = DriveError.alternating(values[0], nv)
        elif len(values) == nv:
            drives = DriveError(gains=tuple(values))
        else:
            raise InvalidArgument("--drive-error", f"one error or {nv} gains", drive_error)
        faults = dataclasses.replace(scenario.faults, drive_error=drives)
        scenario = scenario.replace(faults=faults)
    return scenario


def _drive_values(drive_error: str) -> list[float]:
    """``--drive-error``'s numbers: one relative error in (-1, 1), or a gain per joint."""
    try:
        values = [float(v) for v in drive_error.split(",")]
    except ValueError:
        raise InvalidArgument("--drive-error", "E or K1,K2,... (numbers)", drive_error) from None
    if len(values) == 1 and not -1.0 < values[0] < 1.0:
        expected = "a relative error E in (-1, 1): the drives deliver 1 + E, 1 - E, ..."
        raise InvalidArgument("--drive-error", expected, drive_error)
    return values


def _check_run_numbers(args: argparse.Namespace) -> None:
    """``--speed`` (with ``--viz`` only), ``--force``, ``--stiffness``, ``--duration``:
    numbers > 0; ``--torque-accuracy`` >= 0, ``--drive-error``'s numbers, and that ``--out``
    can be made: each refused by its flag before the task is built."""
    if args.torque_accuracy is not None and not 0 <= args.torque_accuracy < math.inf:
        raise InvalidArgument("--torque-accuracy", "a finite number >= 0", args.torque_accuracy)
    if args.drive_error is not None:
        _drive_values(args.drive_error)
    if args.out is not None:
        make_output_folder(args.out)
    if args.speed is not None and not args.viz:
        raise InvalidArgument("--speed", "--viz with it (it sets the live playback)", "no --viz")
    for flag, value in (
        ("--speed", args.speed),
        ("--force", args.force),
        ("--stiffness", args.stiffness),
        ("--duration", args.duration),
    ):
        if value is not None and not 0 < value < math.inf:
            raise InvalidArgument(flag, "a finite number > 0", value)


def _one_line_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    line: str | None = None,
) -> str:
    return f"adaptive-interaction: warning: {message}\n"


#: The Python argument a refusal names, as the flag that set it (``run``, ``sweep``).
FLAG_OF_ARGUMENT = {
    "robot": "--robot",
    "urdf": "--robot",
    "tip_frame": "--tip-frame",
    "tip_offset": "--tip-offset",
    "locked_joints": "--lock",
}


def _user_error(error: AdaptiveInteractionError, command: str | None = None) -> int:
    """One line on stderr, exit status 2; a refusal of an argument the ``run`` or ``sweep``
    command set by a flag starts with that flag (``--tip-frame (tip_frame): …``)."""
    message = str(error)
    argument = getattr(error, "argument", None) or message.partition(":")[0]
    flag = FLAG_OF_ARGUMENT.get(argument) if command in ("run", "sweep") else None
    if flag is not None and message.startswith(f"{argument}:"):
        message = f"{flag} ({argument}){message[len(argument) :]}"
    print(f"adaptive-interaction: error: {message}", file=sys.stderr)
    return 2
