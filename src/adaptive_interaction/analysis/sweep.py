"""Robustness campaigns: many randomised variants of a scenario, run in parallel.

Each run draws, from its own seed, a :class:`~.variant.Variant` (:mod:`.variant`: what it
perturbs, and when a run diverged). The runs go through any
:class:`concurrent.futures.Executor` (a process pool by default; a Dask distributed
client's ``get_executor()`` works the same), and the result is summarised as counts and
percentiles.
"""

from __future__ import annotations

import json
import multiprocessing
from collections.abc import Callable
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import scenarios
from .._validation import output_file
from ..errors import InvalidArgument
from ..simulation import Scenario
from ..simulation.build import require_engine
from ..simulation.scenario_parts import PLANTS
from .variant import NOMINAL, Variant, drive_range, run_variant


@dataclass(frozen=True)
class SweepResult:
    """Outcomes of a campaign, one dict per run (ordered by variant index), and how it was
    drawn: ``drive_error`` is each joint's drive error range (``±``, 0: exact drives)."""

    scenario: str
    seed: int
    safeguards: bool
    runs: list[dict[str, Any]] = field(default_factory=list)
    stress: bool = False
    plant: str = "pinocchio"
    drive_error: float = NOMINAL["drive_error"]

    @property
    def diverged(self) -> int:
        """Number of diverged runs."""
        return sum(1 for run in self.runs if run["diverged"])

    def summary(self) -> dict[str, Any]:
        """Counts and percentiles (50, 95, max) of the finished runs' metrics."""
        finished = [run for run in self.runs if not run["diverged"]]
        summary: dict[str, Any] = {
            "scenario": self.scenario,
            "seed": self.seed,
            "safeguards": self.safeguards,
            "stress": self.stress,
            "plant": self.plant,
            "drive_error": self.drive_error,
            "runs": len(self.runs),
            "diverged": self.diverged,
        }
        # An unannounced payload picked up mid-task weighs on the estimate as a force does
        # (no sensorless estimate tells them apart): its runs are also left out once.
        unloaded = [run for run in finished if run["variant"]["payload"] == 0.0]
        bounded = [run for run in finished if "inside_bound" in run]
        for key, runs in (
            ("inside_bound", bounded),
            ("inside_bound_no_payload", [run for run in bounded if run in unloaded]),
        ):
            summary[key] = sum(run["inside_bound"] for run in runs) / len(runs) if runs else None
        for key, runs in (
            ("final_force_error", finished),
            ("final_force_error_no_payload", unloaded),
            ("final_estimate_error", finished),
            ("final_error_bound", bounded),
            ("max_tracking_error", finished),
            ("time_to_contact", finished),
        ):
            column = key.removesuffix("_no_payload")
            values = np.array([run[column] for run in runs], dtype=float)
            values = values[np.isfinite(values)]
            summary[key] = (
                {
                    "p50": float(np.percentile(values, 50)),
                    "p95": float(np.percentile(values, 95)),
                    "max": float(np.max(values)),
                }
                if values.size
                else None
            )
        warned: dict[str, int] = {}
        for run in self.runs:
            for kind in {text.split(":", 1)[0] for text in run.get("warnings", [])}:
                warned[kind] = warned.get(kind, 0) + 1
        summary["warned_runs"] = dict(sorted(warned.items()))
        return summary

    def table(self) -> str:
        """The summary as a Markdown table."""
        summary = self.summary()
        lines = [
            f"{self.scenario}{' (stress ranges)' if self.stress else ''} on {self.plant}, "
            f"{len(self.runs)} runs, seed {self.seed}, safeguards "
            f"{'on' if self.safeguards else 'off'}, drives "
            + (f"within ±{self.drive_error:.0%}" if self.drive_error else "exact")
            + f": {self.diverged} diverged",
            "",
            "| metric | p50 | p95 | max |",
            "| --- | --- | --- | --- |",
        ]
        units = {
            "final_force_error": ("final force error", 100.0, "%"),
            "final_force_error_no_payload": (
                "final force error, runs without a mid-task payload",
                100.0,
                "%",
            ),
            "final_estimate_error": ("final estimation error (tared)", 100.0, "%"),
            "final_error_bound": ("reported bound (stiction + model + noise)", 100.0, "%"),
            "max_tracking_error": ("max joint tracking error", 1.0, " rad or m"),
            "time_to_contact": ("time to contact", 1.0, " s"),
        }
        for key, (label, factor, unit) in units.items():
            stats = summary[key]
            if stats is None:
                lines.append(f"| {label} | – | – | – |")
                continue
            cells = " | ".join(f"{factor * stats[p]:.3g}{unit}" for p in ("p50", "p95", "max"))
            lines.append(f"| {label} | {cells} |")
        for key, label in (
            ("inside_bound", "true force inside the reported bound"),
            ("inside_bound_no_payload", "the same, runs without a mid-task payload"),
        ):
            if summary[key] is not None:
                lines.append(f"| {label} | {100 * summary[key]:.3g} % of runs | | |")
        if summary["warned_runs"]:
            counts = ", ".join(f"{kind} in {n}" for kind, n in summary["warned_runs"].items())
            lines += ["", f"Runs warned (each run's warnings are in the JSON): {counts}."]
        return "\n".join(lines)

    def save(self, path: str | Path) -> Path:
        """Write the summary and every run to a JSON file; return its path."""
        path = output_file("path", path)
        payload = {"summary": self.summary(), "runs": self.runs}
        path.write_text(json.dumps(payload, indent=1, default=float))
        return path


def sweep(
    scenario: str | Scenario,
    runs: int,
    seed: int = 0,
    safeguards: bool = True,
    executor: Executor | None = None,
    max_workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    stress: bool = False,
    plant: str = "pinocchio",
    drive_error: float | None = None,
) -> SweepResult:
    """Run ``runs`` randomised variants of a registered scenario.

    Args:
        scenario: A registered scenario name (:func:`adaptive_interaction.scenarios.names`)
            or a :class:`Scenario` (one's own arm's: ``scenarios.arm_task``,
            ``scenarios.identification_first``), shipped to each worker.
        runs: Number of variants, >= 1.
        seed: Campaign seed (variant ``i`` is drawn from ``(seed, i)``).
        safeguards: Run with :func:`~.variant.default_safeguards` (else the paper's laws
            as printed).
        executor: Where to run, any :class:`concurrent.futures.Executor`; default a
            :class:`~concurrent.futures.ProcessPoolExecutor` with ``max_workers`` (where
            processes are spawned, macOS, Windows, call ``sweep`` under
            ``if __name__ == "__main__":``: the workers re-import the main module).
        max_workers: Size of the default process pool (default: the CPU count).
        progress: Called as ``progress(done, total)`` as runs finish.
        stress: Draw from the wide ranges ``variant.STRESS`` instead of ``variant.NOMINAL``.
        plant: The engine every run simulates: ``"pinocchio"`` or ``"mujoco"``.
        drive_error: Each joint's drive error range (uniform in ``±drive_error``), >= 0;
            default the ranges' (3 % nominal, 10 % stress).

    Returns:
        The :class:`SweepResult`.
    """
    if not isinstance(scenario, (str, Scenario)):
        expected = "a registered scenario name or a Scenario"
        raise InvalidArgument("scenario", expected, type(scenario).__name__)
    title = scenarios.get(scenario).name if isinstance(scenario, str) else scenario.name
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise InvalidArgument("runs", "an integer >= 1", repr(runs))
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InvalidArgument("seed", "an integer >= 0", repr(seed))
    if executor is not None and not isinstance(executor, Executor):
        raise InvalidArgument("executor", "a concurrent.futures.Executor", type(executor).__name__)
    if max_workers is not None and (
        isinstance(max_workers, bool) or not isinstance(max_workers, int) or max_workers < 1
    ):
        raise InvalidArgument("max_workers", "an integer >= 1", repr(max_workers))
    for name, flag in (("safeguards", safeguards), ("stress", stress)):
        if not isinstance(flag, bool):
            raise InvalidArgument(name, "True or False", repr(flag))
    if plant not in PLANTS:
        raise InvalidArgument("plant", f"one of {PLANTS}", repr(plant))
    if drive_error is not None and not 0.0 <= drive_error < 0.5:
        raise InvalidArgument("drive_error", "a fraction in [0, 0.5)", drive_error)
    require_engine(plant)  # (else every run would fail on it, each in its own worker)
    if progress is not None and not callable(progress):
        raise InvalidArgument("progress", "a callable progress(done, total)", repr(progress))
    own = executor is None
    # Fresh interpreters, not forks: a fork of a process with threads (a BLAS pool, a
    # robot client's) can inherit a lock held mid-call and hang in the child.
    pool = (
        ProcessPoolExecutor(
            max_workers=max_workers, mp_context=multiprocessing.get_context("spawn")
        )
        if own
        else executor
    )
    assert pool is not None
    try:
        futures: dict[Future[dict[str, Any]], int] = {
            pool.submit(
                run_variant, scenario, Variant.draw(i, seed, stress, drive_error), safeguards, plant
            ): i
            for i in range(runs)
        }
        outcomes: list[dict[str, Any] | None] = [None] * runs
        for done, future in enumerate(as_completed(futures), start=1):
            outcomes[futures[future]] = future.result()
            if progress is not None:
                progress(done, runs)
    finally:
        if own:
            pool.shutdown(cancel_futures=True)
    finished = [o for o in outcomes if o is not None]
    drives = drive_range(stress, drive_error)
    return SweepResult(title, seed, safeguards, finished, stress, plant, drives)
