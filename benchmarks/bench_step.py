"""Control-step benchmarks: the library's step against Pinocchio's own primitives.

Examples:
    python benchmarks/bench_step.py                       # standard arms, table on stdout
    python benchmarks/bench_step.py --chains --plot docs/figures/step_cost_vs_joints.png
    python benchmarks/bench_step.py --save after.json --compare before.json
    python benchmarks/bench_step.py --scenes panda xarm7 --campaign 200   # the targets' rows

Timings are medians / p95 / p99 of per-call times over batches (see
``benchmarks/harness.py``); ratios are to one ``computeJointTorqueRegressor`` call
on the same robot and state, measured in the same process. The table ends with the
rows that have a speed target (public regressor call, free, contact, log-Cholesky and
safeguarded steps) against their targets, the paper scenario's real-time factor and, with
``--campaign``, the wall time of a campaign of paper variants on two processes.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import harness as benchmark  # this folder is on sys.path when the script runs


def plot_growth(report: dict, path: Path) -> None:
    """Step cost against the number of joints of the synthetic chains (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cases = {
        "floor: computeJointTorqueRegressor": "one computeJointTorqueRegressor",
        "floor: rnea": "one rnea",
        "step free (law 8)": "step, free phase (law 8)",
        "step contact (law 15)": "step, contact phase (law 15)",
        "naive step free (baseline)": "hand-written step (baseline)",
    }
    fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    for case, label in cases.items():
        points = sorted(
            (int(t["scene"][5:]), t["median"])
            for t in report["timings"]
            if t["scene"].startswith("chain") and t["case"] == case
        )
        if points:
            n, cost = zip(*points, strict=True)
            ax.plot(n, cost, "o-", label=label)
    ax.set(
        xlabel="number of joints n",
        ylabel="median time per call [µs]",
        title=f"control-step cost vs n ({report['machine']['cpu']})",
    )
    ax.grid(alpha=0.3)
    ax.legend()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--scenes",
        nargs="*",
        default=list(benchmark.STANDARD_SCENES),
        help="robot names or chainN (default: %(default)s)",
    )
    parser.add_argument(
        "--chains",
        action="store_true",
        help=f"add the synthetic chains n = {benchmark.CHAIN_SIZES}",
    )
    parser.add_argument("--repeats", type=int, default=300, help="batches per case")
    parser.add_argument("--batch", type=int, default=10, help="calls per batch")
    parser.add_argument(
        "--no-scenario", action="store_true", help="skip the whole-scenario real-time factor"
    )
    parser.add_argument(
        "--scenario-runs", type=int, default=3, help="runs of the paper scenario (median)"
    )
    parser.add_argument(
        "--campaign",
        type=int,
        default=0,
        metavar="RUNS",
        help="also time a campaign of RUNS paper variants on 2 processes (200: the target's)",
    )
    parser.add_argument("--save", type=Path, help="write the report as JSON")
    parser.add_argument("--compare", type=Path, help="a previous JSON report to compare with")
    parser.add_argument("--plot", type=Path, help="write the cost-vs-joints figure (PNG)")
    args = parser.parse_args(argv)
    for name in ("repeats", "batch", "scenario_runs"):
        if getattr(args, name) < 1:  # one line and exit 2, as the command line's user errors
            print(
                f"bench_step.py: error: --{name.replace('_', '-')}: expected an integer >= 1, "
                f"got "
                f"{getattr(args, name)}",
                file=sys.stderr,
            )
            return 2
    scenes = list(args.scenes)
    if args.chains:
        scenes += [f"chain{n}" for n in benchmark.CHAIN_SIZES]
    report = benchmark.run(
        scenes,
        args.repeats,
        args.batch,
        with_scenario=not args.no_scenario,
        scenario_runs=args.scenario_runs,
        campaign_runs=max(0, args.campaign),
    )
    print(benchmark.format_table(report))
    if args.save:
        benchmark.save(report, args.save)
    if args.compare:
        print()
        print(benchmark.compare(benchmark.load(args.compare), report))
    if args.plot:
        plot_growth(report, args.plot)
    return 0


if __name__ == "__main__":
    sys.exit(main())
