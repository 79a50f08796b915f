"""Robustness campaigns: many randomised variants of a scenario, run in parallel.

Each run draws, from its own seed, a :class:`Variant`: sensor noise and quantisation, a
measurement delay, control-rate jitter, a contact stiffness off the nominal one, a model
error (each link's mass and inertia scaled by a random factor: a density error, so the
controller's model stays a physical rigid body), gains scaled up or down, an unannounced
payload picked up mid-task, a loss and return of contact, and drives that deliver a few
per cent more or less torque than commanded (each joint's own factor, the accuracy stated
to the run as ``torque_accuracy``). The runs go through any
:class:`concurrent.futures.Executor` (a process pool by default; a Dask distributed
client's ``get_executor()`` works the same), and the result is summarised as counts and
percentiles.

A run *diverged* if the simulation raised a library error (non-finite state or torque,
an unreachable reference) or its state left the bound ``max |q̇| ≤ 50 rad/s``.
"""

from __future__ import annotations

import json
import math
import multiprocessing
import warnings
from collections.abc import Callable
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import scenarios
from .._validation import FloatArray, output_file
from ..control.contact_detection import ContactDetection
from ..control.safeguards import Safeguards
from ..dynamics.regressor import Regressor
from ..errors import AdaptiveInteractionError, InvalidArgument
from ..simulation import Scenario, simulate
from ..simulation.drives import DriveError
from ..simulation.faults import Faults, PayloadChange, SurfaceStep
from ..simulation.run import require_engine
from ..simulation.scenario_parts import PLANTS
from .metrics import contact_metrics

#: A run whose joint speed exceeds this diverged (unbounded state) [rad/s].
SPEED_BOUND = 50.0


@dataclass(frozen=True)
class Variant:
    """The perturbations of one run (see the module docstring); drawn by :meth:`draw`."""

    index: int
    seed: int
    encoder_resolution: float
    position_noise: float
    velocity_noise: float
    measurement_delay: int
    rate_jitter: float
    stiffness_factor: float
    model_error: float
    gain_factor: float
    payload: float
    """Weight of the payload picked up mid-task, as a fraction of the desired force (an
    unannounced payload's weight is, to the estimator, a force at the tip)."""
    contact_loss: bool

    adaptation_factor: float = 1.0
    """Adaptation sped up by this factor (``K_π`` and ``K_h`` divided by it)."""
    drive_error: float = 0.0
    """Each joint's drive delivers ``1 + e_j`` times its command, ``e_j`` uniform in
    ``±drive_error`` (drawn by :func:`apply_variant`)."""

    @classmethod
    def draw(
        cls, index: int, seed: int, stress: bool = False, drive_error: float | None = None
    ) -> Variant:
        """The ``index``-th variant of a campaign seeded with ``seed`` (reproducible).

        ``stress`` widens every range past what a tuned cell sees (see ``STRESS``), to find
        where the laws break and what the safeguards change there; ``drive_error``
        replaces the range's drive error (0: exact drives, as campaigns drew before drive
        errors were part of them).
        """
        for name, value in (("index", index), ("seed", seed)):
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
                raise InvalidArgument(name, "an integer >= 0", repr(value))
        rng = np.random.default_rng([seed, index, 1] if stress else [seed, index])
        r = STRESS if stress else NOMINAL
        return cls(
            index=index,
            seed=int(rng.integers(0, 2**31 - 1)),
            encoder_resolution=float(rng.choice(r["encoder_resolution"])),
            position_noise=float(rng.uniform(0.0, r["position_noise"])),
            velocity_noise=float(rng.uniform(0.0, r["velocity_noise"])),
            measurement_delay=int(rng.integers(0, r["measurement_delay"] + 1)),
            rate_jitter=float(rng.uniform(0.0, r["rate_jitter"])),
            stiffness_factor=_log_uniform(rng, r["stiffness_factor"]),
            model_error=float(rng.uniform(0.0, r["model_error"])),
            gain_factor=_log_uniform(rng, r["gain_factor"]),
            payload=float(rng.choice([0.0, rng.uniform(0.0, r["payload"])])),
            contact_loss=bool(rng.random() < 0.5),
            adaptation_factor=_log_uniform(rng, r["adaptation_factor"]),
            drive_error=float(r["drive_error"] if drive_error is None else drive_error),
        )


def _log_uniform(rng: np.random.Generator, bounds: Any) -> float:
    low, high = bounds
    return float(np.exp(rng.uniform(np.log(low), np.log(high))))


#: Ranges of a campaign's perturbations (upper bounds, or (low, high) for log-uniform).
NOMINAL: dict[str, Any] = {
    "encoder_resolution": [0.0, 1e-5, 1e-4],
    "position_noise": 1e-5,
    "velocity_noise": 2e-3,
    "measurement_delay": 1,
    "rate_jitter": 0.2,
    "stiffness_factor": (0.5, 2.0),
    "model_error": 0.01,
    "gain_factor": (0.7, 1.5),
    "payload": 0.2,
    "adaptation_factor": (1.0, 1.0),
    "drive_error": 0.03,
}
#: ``--stress``: ten times the noise, up to 3 periods of delay, 40 % jitter, stiffness
#: × 0.25–4, 3 % model error, gains × 0.5–2, adaptation up to 30 × faster, payloads up to
#: half the desired force, drives off by up to ±10 % (a catalog torque constant's range).
STRESS: dict[str, Any] = {
    "encoder_resolution": [0.0, 1e-4, 1e-3],
    "position_noise": 1e-4,
    "velocity_noise": 2e-2,
    "measurement_delay": 3,
    "rate_jitter": 0.4,
    "stiffness_factor": (0.25, 4.0),
    "model_error": 0.03,
    "gain_factor": (0.5, 2.0),
    "payload": 0.5,
    "adaptation_factor": (1.0, 30.0),
    "drive_error": 0.1,
}


def default_safeguards(scenario: Scenario) -> Safeguards:
    """The safeguards a campaign turns on: the URDF-sized parameter box and force bound
    (10 × the desired force + 10 N), torque limits at the URDF's efforts, and a leakage of
    ``1e-3`` /s (a time constant of 17 minutes: no visible bias over a task).

    The dead zone stays off: at the campaign's noise level (``‖σ‖ ~ 1e-3`` rad/s) a dead
    zone that filters noise also stops ``ĥ`` during the slow approach, and the touch is
    detected late (measured on the paper arm with a 1e-3 rad/s zone: 0.2 s late, with the
    true force at 2.4 × ``h_d`` when it is).
    """
    return Safeguards.recommended(
        Regressor(scenario.robot),
        max_force=10.0 * scenario.task.desired_force + 10.0,
        leakage=1e-3,
    )


def apply_variant(
    scenario: Scenario, variant: Variant, safeguards: bool = True, plant: str | None = None
) -> Scenario:
    """The scenario perturbed by ``variant``, with or without :func:`default_safeguards`,
    on the engine ``plant`` (``"pinocchio"``, ``"mujoco"``; default the scenario's)."""
    if not isinstance(scenario, Scenario):
        raise InvalidArgument("scenario", "a Scenario", type(scenario).__name__)
    if not isinstance(variant, Variant):
        raise InvalidArgument("variant", "a Variant", type(variant).__name__)
    rng = np.random.default_rng(variant.seed)
    regressor = Regressor(scenario.robot)
    initial = (
        regressor.true_parameters()
        if scenario.estimation.initial_parameters is None
        else np.array(scenario.estimation.initial_parameters, dtype=float)
    )
    n_bodies = regressor.n_inertial // 10
    scale = 1.0 + variant.model_error * rng.uniform(-1.0, 1.0, n_bodies)
    initial[: regressor.n_inertial] *= np.repeat(scale, 10)
    nv = scenario.robot.nv
    drive_gains = 1.0 + variant.drive_error * rng.uniform(-1.0, 1.0, nv)
    gains = scenario.gains
    k_d = np.asarray(gains.k_d, dtype=float) * variant.gain_factor
    lam = np.asarray(gains.lam, dtype=float) * variant.gain_factor
    k_pi = np.asarray(gains.k_pi, dtype=float) / variant.adaptation_factor
    k_h = np.asarray(gains.k_h, dtype=float) / variant.adaptation_factor
    faults = _variant_faults(scenario, variant, drive_gains)
    no_position_noise = scenario.robot.nq != scenario.robot.nv
    changes: dict[str, Any] = {
        "name": f"{scenario.name}#{variant.index}",
        "gains": type(gains)(k_d=k_d, lam=lam, k_pi=k_pi, k_h=k_h),
        "initial_parameters": initial,
        "encoder_resolution": 0.0 if no_position_noise else variant.encoder_resolution,
        "position_noise": 0.0 if no_position_noise else variant.position_noise,
        "velocity_noise": variant.velocity_noise,
        # The accuracy the campaign states for its prior: the standard deviation of the
        # factor it drew each body's parameters with (uniform in ±model_error).
        "model_uncertainty": variant.model_error / math.sqrt(3.0),
        # And for its drives (uniform in ±drive_error); exact drives are stated as such.
        "torque_accuracy": variant.drive_error / math.sqrt(3.0),
        "seed": variant.seed,
        "faults": faults,
        "contact_detection": ContactDetection.for_force(scenario.task.desired_force),
        "safeguards": None,
        "plant": scenario.physics.plant if plant is None else plant,
    }
    perturbed = scenario.replace(**changes)
    if safeguards:
        guard = default_safeguards(scenario)
        lower, upper = np.asarray(guard.parameter_lower), np.asarray(guard.parameter_upper)
        perturbed = perturbed.replace(
            safeguards=guard, initial_parameters=np.clip(initial, lower, upper)
        )
    return perturbed


def _variant_faults(scenario: Scenario, variant: Variant, drive_gains: FloatArray) -> Faults:
    """The faults of ``variant`` in ``scenario``'s task: delay, jitter, stiffness, the
    contact loss and payload placed in the task, saturation, the drives' gains."""
    task_start = scenario.free_duration
    task = scenario.task.task_duration
    depth = 3.0 * scenario.task.desired_force / scenario.task.contact.stiffness
    return Faults(
        measurement_delay=variant.measurement_delay,
        rate_jitter=variant.rate_jitter,
        stiffness_factor=variant.stiffness_factor,
        surface_step=SurfaceStep(task_start + 0.45 * task, 0.1 * task, depth)
        if variant.contact_loss
        else None,
        payload_change=PayloadChange(
            task_start + 0.3 * task,
            variant.payload * scenario.task.desired_force / scenario.plant_model.gravity_magnitude,
        )
        if variant.payload > 0.0
        else None,
        torque_saturation=True,
        drive_error=DriveError(gains=tuple(drive_gains)) if variant.drive_error > 0 else None,
    )


def run_variant(
    scenario: str | Scenario, variant: Variant, safeguards: bool = True, plant: str | None = None
) -> dict[str, Any]:
    """Run one variant of a scenario (a registered name, or a :class:`Scenario`: one's own
    arm's) on the engine ``plant`` (default the scenario's); return its outcome (a
    JSON-able dict).

    A top-level function of a name or a picklable scenario and plain data, so that it can
    be shipped to a process pool or a cluster worker.
    """
    base = scenarios.get(scenario) if isinstance(scenario, str) else scenario
    scenario = apply_variant(base, variant, safeguards, plant)
    outcome: dict[str, Any] = {"variant": asdict(variant), "diverged": False, "reason": ""}
    # A worker's warnings go into its outcome (a pool would print them raw, with the
    # worker's source lines, once per run), each kind and text once.
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            log = simulate(scenario)
        except AdaptiveInteractionError as error:
            outcome.update(diverged=True, reason=f"{type(error).__name__}: {error}")
            log = None
    outcome["warnings"] = list(dict.fromkeys(f"{w.category.__name__}: {w.message}" for w in caught))
    if log is None:
        return outcome
    top_speed = float(np.max(np.abs(log.dq)))
    if not math.isfinite(top_speed) or top_speed > SPEED_BOUND:
        outcome.update(diverged=True, reason=f"unbounded state: max |dq| = {top_speed:.3g} rad/s")
        return outcome
    metrics = contact_metrics(log, scenario)
    # The force the loop regulates is the tared estimate ĥ − b (see contact_detection).
    tare = np.asarray(log.metadata.get("tare") or np.zeros(6), dtype=float)
    normal = scenario.task.contact.normal
    final = log.t >= log.t[-1] - scenario.task.window
    normal_error = (log.h_hat[final, :3] - tare[:3] - log.h[final, :3]) @ normal
    estimate_error = float(np.mean(np.abs(normal_error)) / scenario.task.desired_force)
    # The bound is of the estimate's bias: the mean over the window against it.
    bias = abs(float(np.mean(normal_error))) / scenario.task.desired_force
    touching = np.flatnonzero(log.in_contact & (log.t >= scenario.free_duration))
    error_bound = metrics["final_error_bound"] / scenario.task.desired_force
    outcome.update(
        final_force_error=metrics["final_force_error"],
        final_estimate_error=estimate_error,
        final_error_bound=error_bound,
        inside_bound=bool(bias <= error_bound),
        max_tracking_error=metrics["task_joint_error"],
        time_to_contact=float(log.t[touching[0]] - scenario.free_duration)
        if touching.size
        else float("nan"),
        max_speed=top_speed,
    )
    return outcome


@dataclass(frozen=True)
class SweepResult:
    """Outcomes of a campaign, one dict per run (ordered by variant index)."""

    scenario: str
    seed: int
    safeguards: bool
    runs: list[dict[str, Any]] = field(default_factory=list)
    stress: bool = False
    plant: str = "pinocchio"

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
            f"{len(self.runs)} "
            f"runs, seed {self.seed}, safeguards {'on' if self.safeguards else 'off'}: "
            f"{self.diverged} diverged",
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
        safeguards: Run with :func:`default_safeguards` (else the paper's laws as printed).
        executor: Where to run, any :class:`concurrent.futures.Executor`; default a
            :class:`~concurrent.futures.ProcessPoolExecutor` with ``max_workers`` (where
            processes are spawned, macOS, Windows, call ``sweep`` under
            ``if __name__ == "__main__":``: the workers re-import the main module).
        max_workers: Size of the default process pool (default: the CPU count).
        progress: Called as ``progress(done, total)`` as runs finish.
        stress: Draw from the wide ranges ``STRESS`` instead of ``NOMINAL``.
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
    return SweepResult(title, seed, safeguards, finished, stress, plant)
