"""Both polarised regressor calls as one: a call on a model holding two copies of the arm.

Examples:
    python benchmarks/doubled_model.py                       # paper, Panda, xArm7
    python benchmarks/doubled_model.py --robots ur5 --runs 5

The Slotine–Li regressor (eq. 2) takes two ``pin.computeJointTorqueRegressor`` calls, 2× by
construction. A model made of two copies of the arm side by side (``pin.appendModel``) has,
in one call at the stacked state ``[q₁; q₂]``, the two arms' regressors as its diagonal
blocks, bit for bit (tests/test_floors.py), and zero off them. So the one call saves what
two calls pay twice: Python's binding and dispatch, not Pinocchio's arithmetic. This script
measures how much that is per arm, as the ratio of each variant to one call on the arm.
Not part of the package; nothing here is a timed test.
"""

from __future__ import annotations

import argparse
import sys

import harness  # this folder is on sys.path when the script runs
import numpy as np
import pinocchio as pin

from adaptive_interaction.robot import Robot


def doubled(model: pin.Model) -> pin.Model:
    """Two copies of ``model`` side by side (the second's frames and joints prefixed ``b_``),
    with ``model``'s gravity."""
    copy = model.copy()
    for i in range(len(copy.frames)):
        frame = copy.frames[i]
        frame.name = "b_" + frame.name
        copy.frames[i] = frame
    for i in range(len(copy.names)):
        copy.names[i] = "b_" + copy.names[i]
    both = pin.appendModel(model, copy, 0, pin.SE3.Identity())
    both.gravity = model.gravity
    return both


def states(model: pin.Model, seed: int = 0) -> tuple[np.ndarray, ...]:
    """Two random states ``(q, v, a)`` of ``model``, as six arrays."""
    rng = np.random.default_rng(seed)
    pin.seed(seed)
    return tuple(
        x
        for _ in range(2)
        for x in (
            pin.randomConfiguration(model),
            rng.standard_normal(model.nv),
            rng.standard_normal(model.nv),
        )
    )


def ratios(robot: Robot, runs: int, repeats: int) -> dict[str, float]:
    """Median over ``runs`` of the per-call medians of two calls and of one doubled call,
    each over one call on the arm."""
    model = robot.model
    data, both = model.createData(), doubled(model)
    both_data = both.createData()
    q1, v1, a1, q2, v2, a2 = states(model)
    stacked = [np.concatenate(pair) for pair in ((q1, q2), (v1, v2), (a1, a2))]
    regressor = pin.computeJointTorqueRegressor
    cases = {
        "one call": lambda: regressor(model, data, q1, v1, a1),
        "two calls": lambda: (
            regressor(model, data, q1, v1, a1),
            regressor(model, data, q2, v2, a2),
        ),
        "one call, doubled model": lambda: regressor(both, both_data, *stacked),
    }
    per_run = {name: [] for name in cases}
    for _ in range(runs):
        medians = {name: float(np.median(harness.measure(f, repeats))) for name, f in cases.items()}
        for name, median in medians.items():
            per_run[name].append(median / medians["one call"])
    return {name: float(np.median(values)) for name, values in per_run.items()}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="*", default=["paper_2dof", "panda", "xarm7"])
    parser.add_argument("--runs", type=int, default=9, help="runs per robot (median of runs)")
    parser.add_argument("--repeats", type=int, default=300, help="batches per case and run")
    args = parser.parse_args(argv)
    print(f"{'robot':<12}{'two calls':>12}{'one doubled':>14}   (ratio to one call)")
    for name in args.robots:
        result = ratios(harness.scene_robot(name), args.runs, args.repeats)
        print(f"{name:<12}{result['two calls']:>11.2f}×{result['one call, doubled model']:>13.2f}×")
    return 0


if __name__ == "__main__":
    sys.exit(main())
