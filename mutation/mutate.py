"""Mutation testing of the control, estimation, force-loop, detection, safeguards and metrics
code with mutmut (3.x), one module at a time, each with only its own fast tests.

Not part of CI: a tool you run after changing a module or its tests, to see which deliberate
bugs the tests let through. Each module is mutated in its own sandbox under
``mutation/.work/<name>/`` (a copy of ``src/``, ``robots/``, ``pyproject.toml`` and only the
module's test files), so mutmut's stats run and each mutant cost seconds, not the full suite.

Usage (from the repository root, with the ``dev`` extra installed)::

    python mutation/mutate.py                      # every module, summary table
    python mutation/mutate.py force_loop metrics   # some modules
    python mutation/mutate.py --list               # the modules and their tests
    python mutation/mutate.py --sample 120 observer  # at most 120 mutants, drawn with --seed

The summary (generated, killed, survived, no tests, timeout) is printed and written to
``mutation/.work/summary.json``; survivors are listed with ``mutmut show <name>`` run in the
module's sandbox. Equivalent survivors are recorded in ``mutation/EQUIVALENT.md``.
"""

from __future__ import annotations

import argparse
import json
import random
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
WORK = ROOT / "mutation" / ".work"
PACKAGE = "src/adaptive_interaction"


@dataclass(frozen=True)
class Target:
    """A module to mutate and the fast tests that are its runner."""

    source: str  # path under src/adaptive_interaction
    tests: tuple[str, ...]  # test files (or node ids) under tests/


TARGETS: dict[str, Target] = {
    "force_loop": Target("control/force_loop.py", ("test_force_loop.py",)),
    "contact_detection": Target("control/contact_detection.py", ("test_contact_detection.py",)),
    "safeguards": Target(
        "control/safeguards.py", ("test_safeguards.py", "test_safeguard_settings.py")
    ),
    "metrics": Target("analysis/metrics.py", ("test_metrics.py",)),
    "controller": Target(
        "control/controller.py",
        ("test_controller.py", "test_safeguards.py", "test_bumpless_changes.py"),
    ),
    "laws": Target(
        "control/laws.py",
        ("test_laws.py", "test_controller.py", "test_physical.py", "test_consistent.py"),
    ),
    "observer": Target("estimation/observer.py", ("test_observer.py",)),
    "step_period": Target(
        "control/step_period.py",
        ("test_gain_changes.py", "test_controller.py", "test_bumpless_changes.py"),
    ),
    "nonnegative_entries": Target(
        "dynamics/nonnegative_entries.py",
        ("test_physical.py", "test_massless_bodies.py", "test_consistent.py"),
    ),
    "friction_stiffness": Target("simulation/friction_stiffness.py", ("test_plants.py",)),
    "momentum": Target("estimation/momentum.py", ("test_observer.py",)),
    "wrench": Target("dynamics/wrench.py", ("test_wrench_selection.py", "test_controller.py")),
    "augmented": Target("dynamics/augmented.py", ("test_regressor.py", "test_base_parameters.py")),
    "joint_map": Target("simulation/mujoco/joint_map.py", ("test_mujoco.py",)),
}

#: Always copied into a sandbox's tests/ (fixtures and helpers the test files import).
TEST_SUPPORT = (
    "__init__.py",
    "conftest.py",
    "arms.py",
    "small_arms.py",
    "step_inputs.py",
    "must_shows.py",
)

STATUS = re.compile(r"^\s+(\S+): (\w[\w ]*)$")


def _sandbox(name: str, target: Target) -> Path:
    """A fresh copy of the package and of the module's tests, with mutmut's configuration."""
    box = WORK / name
    if box.exists():
        shutil.rmtree(box)
    (box / "tests").mkdir(parents=True)
    shutil.copytree(ROOT / "src", box / "src", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "robots", box / "robots")
    tests = sorted({t.split("::")[0] for t in target.tests} | set(TEST_SUPPORT))
    for test in tests:
        if (ROOT / "tests" / test).exists():
            shutil.copy2(ROOT / "tests" / test, box / "tests" / test)
    selection = [f"tests/{t}" for t in target.tests if (ROOT / "tests" / t.split("::")[0]).exists()]
    config = (ROOT / "pyproject.toml").read_text()
    config += (
        "\n[tool.mutmut]\n"
        f'source_paths = ["{PACKAGE}"]\n'
        f'only_mutate = ["{PACKAGE}/{target.source}"]\n'
        f"pytest_add_cli_args_test_selection = {json.dumps([*selection, '-m', 'not slow'])}\n"
        'pytest_add_cli_args = ["-p", "no:cacheprovider", "-q", "-p", "no:xdist"]\n'
        'also_copy = ["robots"]\n'
    )
    (box / "pyproject.toml").write_text(config)
    return box


def _mutmut(box: Path, *args: str) -> str:
    result = subprocess.run(
        [sys.executable, "-m", "mutmut", *args],
        cwd=box,
        capture_output=True,
        text=True,
        check=False,
    )
    return result.stdout + result.stderr


def _statuses(box: Path) -> dict[str, str]:
    statuses = {}
    for line in _mutmut(box, "results", "--all", "true").splitlines():
        match = STATUS.match(line)
        if match:
            statuses[match.group(1)] = match.group(2)
    return statuses


def run(name: str, sample: int | None, seed: int, children: int) -> dict[str, object]:
    """Mutate one module; return its counts and its survivors."""
    target = TARGETS[name]
    box = _sandbox(name, target)
    if sample is None:
        log = _mutmut(box, "run", "--max-children", str(children))
    else:
        # Generate every mutant (and the stats) with a filter that runs none, then draw.
        _mutmut(box, "run", "--max-children", str(children), "*__mutmut_0")
        names = sorted(_statuses(box))
        chosen = sorted(random.Random(seed).sample(names, min(sample, len(names))))
        log = _mutmut(box, "run", "--max-children", str(children), *chosen)
    (box / "run.log").write_text(log)
    statuses = _statuses(box)
    if sample is not None:
        statuses = {k: v for k, v in statuses.items() if k in set(chosen)}
    counts: dict[str, int] = {}
    for status in statuses.values():
        counts[status] = counts.get(status, 0) + 1
    survivors = sorted(k for k, v in statuses.items() if v != "killed")
    return {"module": target.source, "total": len(statuses), **counts, "not_killed": survivors}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("modules", nargs="*", help=f"among {sorted(TARGETS)} (default: all)")
    parser.add_argument("--sample", type=int, default=None, help="at most this many mutants")
    parser.add_argument("--seed", type=int, default=17, help="seed of the sample")
    parser.add_argument("--children", type=int, default=2, help="parallel mutant runs")
    parser.add_argument("--list", action="store_true", help="print the modules and exit")
    args = parser.parse_args(argv)
    if args.list:
        for name, target in TARGETS.items():
            print(f"{name:18s} {target.source:32s} {' '.join(target.tests)}")
        return 0
    unknown = set(args.modules) - set(TARGETS)
    if unknown:
        parser.error(f"unknown modules {sorted(unknown)}; known: {sorted(TARGETS)}")
    summary_path = WORK / "summary.json"
    summary = json.loads(summary_path.read_text()) if summary_path.exists() else {}
    for name in args.modules or list(TARGETS):
        summary[name] = run(name, args.sample, args.seed, args.children)
        row = summary[name]
        print(
            f"{name:18s} total {row['total']:4d}  killed {row.get('killed', 0):4d}  "
            f"survived {row.get('survived', 0):3d}  other "
            f"{row['total'] - row.get('killed', 0) - row.get('survived', 0):3d}",
            flush=True,
        )
        summary_path.write_text(json.dumps(summary, indent=2))  # after each module
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
