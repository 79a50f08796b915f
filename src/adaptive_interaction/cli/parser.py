"""The ``adaptive-interaction`` argument parser: its subcommands and their options."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any, NoReturn

from ..simulation.scenario_parts import PLANTS


class _OneLineParser(argparse.ArgumentParser):
    """Usage errors as one line on stderr, exit 2, like the library's own user errors."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"adaptive-interaction: error: {message} (see --help)\n")


def _add_robot_options(run_parser: argparse.ArgumentParser) -> None:
    """``run --robot`` and the options that size its task."""
    run_parser.add_argument(
        "--robot",
        help="your arm: a URDF path (or a robot name); the table task sized to it "
        "instead of SCENARIO",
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
    _add_model_error_options(run_parser)


def _add_model_error_options(run_parser: argparse.ArgumentParser) -> None:
    """``--robot``'s arm as it really is (``--payload``, ``--mass-scale``) and the
    identification that answers it (``--identify`` and its motion's options)."""
    run_parser.add_argument(
        "--payload",
        type=float,
        help="with --robot: a mass at the tool the URDF does not have [kg] (identified first)",
    )
    run_parser.add_argument(
        "--payload-com",
        dest="payload_center",
        nargs=3,
        type=float,
        metavar=("X", "Y", "Z"),
        help="with --payload: its centre of mass in the tip frame [m] (0 0 0)",
    )
    run_parser.add_argument(
        "--mass-scale",
        type=float,
        help="with --robot: the arm's every body this many times as heavy as its URDF says "
        "(identified first)",
    )
    run_parser.add_argument(
        "--identify",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="with --robot: identify the arm in a designed motion first (default: whenever "
        "--payload or --mass-scale makes the model wrong; the motion is cached per arm)",
    )
    run_parser.add_argument(
        "--identify-duration",
        type=float,
        help="with --identify: the identification motion's length [s] (15)",
    )
    run_parser.add_argument(
        "--identify-limit",
        dest="identify_limits",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="with --identify: a bound of the motion, e.g. position_margin=0.2 [rad], "
        "prismatic_margin=0.02 [m], torque_fraction=0.6 (repeatable)",
    )


def _add_drive_options(run_parser: argparse.ArgumentParser) -> None:
    """``run --drive-error`` (the plant's drives) and ``--torque-accuracy`` (the stated one)."""
    run_parser.add_argument(
        "--drive-error",
        metavar="E|K1,K2,...",
        help="simulate drives that deliver other torques than commanded: one relative "
        "error E (+E, -E, +E, ... over the joints) or each joint's gain K",
    )
    run_parser.add_argument(
        "--torque-accuracy",
        type=float,
        help="how well your drives deliver the commanded torque (relative standard "
        "deviation; default 0.0577, a catalog torque constant's +-10 %%)",
    )


def build_parser() -> argparse.ArgumentParser:
    parser = _OneLineParser(
        prog="adaptive-interaction",
        description="Sensorless force/position control: adaptive interaction control with "
        "contact-force estimation (Slotine-Li + wrench estimation + outer force loop).",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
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
    _add_drive_options(run_parser)
    _add_plant_option(run_parser, None)
    run_parser.add_argument(
        "--viz",
        action="store_true",
        help="stream the run to a meshcat viewer on 127.0.0.1 (prints its URL)",
    )
    run_parser.add_argument(
        "--speed", type=float, help="with --viz: playback speed relative to real time (1)"
    )
    run_parser.add_argument(
        "--record",
        action="store_true",
        help="write replay.html: an offline meshcat replay of the run",
    )
    _add_franka_parser(commands)
    commands.add_parser("scenarios", help="list the registered scenarios")
    commands.add_parser(
        "bench",
        help="time the control step against Pinocchio's primitives (source checkout; "
        "the arguments go to benchmarks/bench_step.py, see its --help)",
        add_help=False,
    )
    _add_sweep_parser(commands)
    return parser


def _add_sweep_parser(commands: Any) -> None:
    """``sweep SCENARIO`` and its campaign's options."""
    sweep_parser = commands.add_parser(
        "sweep", help="robustness campaign: N randomised variants (faults, model errors, gains)"
    )
    sweep_parser.add_argument(
        "scenario", nargs="?", default=None, help="scenario name; see 'scenarios'"
    )
    sweep_parser.add_argument(
        "--runs", type=int, default=200, help="number of variants (default: 200)"
    )
    sweep_parser.add_argument("--seed", type=int, default=0, help="campaign seed (default: 0)")
    sweep_parser.add_argument(
        "--no-safeguards", action="store_true", help="the paper's laws as printed"
    )
    sweep_parser.add_argument(
        "--drive-error",
        type=float,
        help="each joint's drive off by up to +-E (default 0.03; 0.1 with --stress; 0: exact)",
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
    _add_robot_options(sweep_parser)


def _add_franka_parser(commands: Any) -> None:
    """``franka HOST | --sim`` and its task options."""
    franka = commands.add_parser(
        "franka",
        help="the table task on a Franka over libfranka (the [franka] extra); "
        "--sim: on the simulated FR3 behind the same protocol",
    )
    franka.add_argument("host", nargs="?", help="the robot's address (not with --sim)")
    franka.add_argument(
        "--sim", action="store_true", help="start franky-sim's FR3 here, a table under the tool"
    )
    franka.add_argument("--urdf", type=Path, help="the robot's URDF (default: the FR3's)")
    franka.add_argument("--force", type=float, default=5.0, help="set force [N] (5)")
    franka.add_argument(
        "--stiffness", type=float, default=5000.0, help="surface stiffness guess [N/m] (5000)"
    )
    franka.add_argument("--duration", type=float, help="contact task [s] (9)")
    franka.add_argument(
        "--identify",
        action="store_true",
        help="identify the arm and its load in 15 s of motion first (designing it: 1-2 min)",
    )
    franka.add_argument(
        "--realtime", action="store_true", help="require a real-time kernel (a robot only)"
    )
    franka.add_argument(
        "--payload", type=float, default=0.0, help="with --sim: an unknown mass under the hand [kg]"
    )
    franka.add_argument(
        "--out", type=Path, default=Path("out/franka"), help="output folder (default: out/franka)"
    )
    franka.add_argument("--no-progress", action="store_true", help="hide the progress bar")


def _add_plant_option(parser: argparse.ArgumentParser, default: str | None) -> None:
    parser.add_argument(
        "--plant",
        choices=PLANTS,
        default=default,
        help="simulation engine: pinocchio (built-in) or mujoco (the [mujoco] extra); "
        + ("default: the scenario's" if default is None else f"default: {default}"),
    )


def _version() -> str:
    """The installed package's version (the distribution's metadata, else the source's)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("adaptive-interaction")
    except PackageNotFoundError:
        from .. import __version__

        return __version__
