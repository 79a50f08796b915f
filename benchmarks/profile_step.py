"""Where the time goes: a control step and a simulated millisecond, broken down.

Examples:
    python benchmarks/profile_step.py                    # both breakdowns, paper + Panda
    python benchmarks/profile_step.py --robot xarm7 --cprofile 25
    python benchmarks/profile_step.py --scenario paper --cprofile 30

Two views:

* ``perf_counter`` breakdown: the median time [µs] of each part of the simulation loop
  (reference, controller step, plant step, logging) and of the controller step's own parts
  (mixing product, Jacobian, regressor, laws), each timed alone on the same state, beside
  the Pinocchio primitives they call;
* ``cProfile``: the functions with the most own time over a whole simulated scenario.

Not part of the package (like ``harness.py``); nothing here is a timed test.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import sys
import time
from collections.abc import Callable

import harness  # this folder is on sys.path when the script runs
import numpy as np
import pinocchio as pin

from adaptive_interaction import scenarios
from adaptive_interaction.control import AdaptiveInteractionController, Gains, Phase
from adaptive_interaction.dynamics.regressor import Regressor
from adaptive_interaction.simulation import simulate
from adaptive_interaction.simulation.build import (
    build_controller,
    build_plant,
    build_tracker,
    task_start_configuration,
)
from adaptive_interaction.simulation.run import _Run


def _median(function: Callable[[], object], repeats: int = 300) -> tuple[float, float]:
    times = harness.measure(function, repeats)
    return float(np.median(times)), float(np.percentile(times, 95))


def step_breakdown(name: str) -> list[tuple[str, float, float]]:
    """Median and p95 [µs] of a free step's parts on robot ``name`` (each timed alone)."""
    robot = harness.scene_robot(name)
    model, data = robot.model, robot.model.createData()
    q, dq, q_d, dq_d, ddq_d = harness._state(robot)
    regressor = Regressor(robot)
    ctrl = AdaptiveInteractionController(regressor, gains=Gains(), phase=Phase.FREE)
    contact = AdaptiveInteractionController(regressor, gains=Gains(), phase=Phase.CONTACT)
    ctrl.step(q, dq, q_d, dq_d, ddq_d, 1e-3)
    mixing, frame = ctrl._mixing, robot.tip_frame_id
    Y = np.zeros((robot.nv, regressor.n_params))
    rows = ctrl._buffers.Y_aT
    p = regressor.n_params
    parts: dict[str, Callable[[], object]] = {
        "floor: computeJointTorqueRegressor": lambda: pin.computeJointTorqueRegressor(
            model, data, q, dq, ddq_d
        ),
        "floor: rnea": lambda: pin.rnea(model, data, q, dq, ddq_d),
        "floor: frame Jacobian": lambda: pin.computeFrameJacobian(
            model, data, q, frame, pin.LOCAL_WORLD_ALIGNED
        ),
        "mixing product (w = M z)": lambda: mixing.apply(q, dq, q_d, dq_d, ddq_d),
        "Regressor.__call__(out=Y)": lambda: regressor(q, dq, dq_d, ddq_d, out=Y),
        "Regressor.evaluate (unchecked)": lambda: regressor.evaluate(q, dq, dq_d, ddq_d, Y),
        "regressor, polarised, into Y_aT": lambda: regressor.evaluate_polarized(
            q,
            dq,
            mixing.dq_r,
            mixing.ddq_r,
            mixing.half_sum,
            mixing.half_difference,
            rows[:p],
            transposed=True,
        ),
        "dot(Y_aT, sigma_dt)": lambda: np.dot(rows, mixing.sigma_dt, out=ctrl._estimate.gradient),
        "step free": lambda: ctrl.step(q, dq, q_d, dq_d, ddq_d, 1e-3),
        "step contact": lambda: contact.step(q, dq, q_d, dq_d, ddq_d, 1e-3),
    }
    return [(case, *_median(function)) for case, function in parts.items()]


def loop_breakdown(name: str, steps: int = 2000) -> list[tuple[str, float, float]]:
    """Median and p95 [µs] per control step of each stage of :func:`simulate`'s loop on
    scenario ``name`` (run for ``steps`` steps with timers between the stages)."""
    scenario = scenarios.get(name)
    ctrl = build_controller(scenario)
    tracker = build_tracker(scenario)
    q_task = task_start_configuration(scenario, tracker)
    run = _Run(scenario, ctrl, tracker, q_task, build_plant(scenario))
    steps = min(steps, run.steps)
    clock = time.perf_counter_ns
    stages = ("reference", "controller", "monitors", "plant", "whole step")
    times = np.zeros((len(stages), steps))
    plant, dt = run.plant, scenario.dt
    for k in range(steps):
        t0 = clock()
        command = run.schedule.reference(k, run.t, dt, ctrl.h_hat, ctrl.h_hat_rate)
        if command.phase is not None:
            ctrl.phase = command.phase
        q_d, dq_d, ddq_d = command[:3]
        t1 = clock()
        q, dq = plant.q, plant.dq
        tau = ctrl.step(q, dq, q_d, dq_d, ddq_d, dt).copy()
        t2 = clock()
        run.monitors.record(k, q, dq, tau, dt)
        t3 = clock()
        plant.step(tau, dt)
        t4 = clock()
        run.t += dt
        times[:4, k] = np.diff([t0, t1, t2, t3, t4]) / 1e3
    # The whole step as simulate runs it (reference, step, monitors, plant and the log).
    fresh = _Run(
        scenario, build_controller(scenario), build_tracker(scenario), q_task, build_plant(scenario)
    )
    for k in range(steps):
        t0 = clock()
        fresh.step(k, None)
        times[4, k] = (clock() - t0) / 1e3
    return [
        (stage, float(np.median(row)), float(np.percentile(row, 95)))
        for stage, row in zip(stages, times, strict=True)
    ]


def real_time_factor(name: str) -> float:
    """Simulated over wall time of a whole run of scenario ``name``."""
    return harness.scenario_real_time_factor(name)["real_time_factor"]


def profile(name: str, top: int) -> str:
    """cProfile of a whole run of scenario ``name``: the ``top`` functions by own time."""
    scenario = scenarios.get(name)
    profiler = cProfile.Profile()
    profiler.enable()
    simulate(scenario)
    profiler.disable()
    stream = io.StringIO()
    pstats.Stats(profiler, stream=stream).sort_stats("tottime").print_stats(top)
    return stream.getvalue()


def _table(title: str, rows: list[tuple[str, float, float]]) -> str:
    lines = [title, f"  {'part':40s} {'median µs':>10s} {'p95 µs':>9s}"]
    lines += [f"  {case:40s} {median:10.2f} {p95:9.2f}" for case, median, p95 in rows]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="panda", help="robot of the step breakdown")
    parser.add_argument("--scenario", default="paper", help="scenario of the loop breakdown")
    parser.add_argument("--cprofile", type=int, default=0, help="print the top N functions")
    args = parser.parse_args(argv)
    print(_table(f"control step, {args.robot}", step_breakdown(args.robot)))
    print(_table(f"simulated step, scenario {args.scenario}", loop_breakdown(args.scenario)))
    print(f"scenario {args.scenario}: {real_time_factor(args.scenario):.1f}× real time")
    if args.cprofile:
        print(profile(args.scenario, args.cprofile))
    return 0


if __name__ == "__main__":
    sys.exit(main())
