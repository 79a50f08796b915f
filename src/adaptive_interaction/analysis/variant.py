"""One run of a robustness campaign: a :class:`Variant` drawn from its seed, applied to a
scenario, run and scored.

A variant draws sensor noise and quantisation, a measurement delay, control-rate jitter, a
contact stiffness off the nominal one, a model error (each link's mass and inertia scaled by
a random factor: a density error, so the controller's model stays a physical rigid body),
gains scaled up or down, an unannounced payload picked up mid-task, a loss and return of
contact, and drives that deliver a few per cent more or less torque than commanded (each
joint's own factor, the accuracy stated to the run as ``torque_accuracy``).

A run *diverged* if the simulation raised a library error (non-finite state or torque,
an unreachable reference) or its state left the bound ``max |q̇| ≤ 50 rad/s``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from .. import scenarios
from .._validation import FloatArray
from ..control.contact_detection import ContactDetection
from ..control.safeguards import Safeguards
from ..dynamics.regressor import Regressor
from ..errors import AdaptiveInteractionError, InvalidArgument
from ..simulation import Scenario, simulate
from ..simulation.drives import DriveError
from ..simulation.faults import Faults, PayloadChange, SurfaceStep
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
            drive_error=drive_range(stress, drive_error),
        )


def drive_range(stress: bool, drive_error: float | None) -> float:
    """The drives' error range of a campaign: ``drive_error``, else its ranges' own."""
    return float(
        (STRESS if stress else NOMINAL)["drive_error"] if drive_error is None else drive_error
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
