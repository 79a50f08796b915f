"""Numbers that say whether a run did what the paper promises (Figs. 2–5).

All are taken from a :class:`~adaptive_interaction.simulation.Log`; "final" means over the
last ``window`` seconds of the run, "task" over the contact task (after any free phase).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from .._validation import FloatArray
from ..errors import InvalidArgument
from ..simulation import ContactPlane, Log, Scenario, Surface
from .identification_metrics import identification_metrics
from .surface_metrics import surface_metrics

#: The unit of each metric as ``run`` prints it: ``"× h_d"`` is a ratio to the set point,
#: ``"rad|m"`` a joint error (metres on a slider), ``"N m|N"`` a joint torque (N on a slider).
METRIC_UNITS: dict[str, str] = {
    "desired_force": "N",
    "contact_stiffness": "N/m",
    "final_normal_force": "N",
    "final_normal_estimate": "N",
    "final_force_error": "× h_d",
    "final_estimate_error": "× h_d",
    "final_estimation_error": "× h_d",
    "final_tangential_estimate": "N",
    "final_stiction_bound": "N",
    "final_model_bound": "N",
    "final_noise_bound": "N",
    "final_error_bound": "N",
    "slide_normal_estimation_error": "× h_d",
    "slide_tangential_estimation_error": "× h_d",
    "final_tangential_estimation_error": "× h_d",
    "final_joint_error": "rad|m",
    "task_joint_error": "rad|m",
    "final_penetration": "m",
    "expected_penetration": "m",
    "penetration_error": "× expected",
    "task_tangential_path_error": "m",
    "time_to_contact": "s",
    "joint_limit_violation": "rad|m",
    "peak_effort_fraction": "× effort limit",
    "task_peak_force": "× h_d",
    "free_phase_contact_force": "N",
    "initial_torque_error": "N m|N",
    "identified_torque_error": "N m|N",
    "torque_error_reduction": "×",
    "excited_combinations": "count",
    "smallest_excitation": "(normalised)",
    "excitation_condition": "×",
    "final_surface_force_error": "× h_d",
    "final_normal_angle_error": "rad",
    "final_normal_angle_error_deg": "deg",
    "final_tangential_path_error": "m",
    "task_normal_angle_error": "rad",
    "task_tangential_path_error_surface": "m",
}


#: What each metric of :data:`METRIC_UNITS` measures, in one line (docs/api.md's table).
#: "Estimate" compares ``ĥ`` with the set point ``h_d``; "estimation" compares it with the
#: true wrench ``h``. "Final": over the last ``window`` seconds; "task": from the task start.
METRIC_MEANINGS: dict[str, str] = {
    "desired_force": "the set point h_d",
    "contact_stiffness": "the surface's stiffness k",
    "final_normal_force": "mean true normal force n·h, final window",
    "final_normal_estimate": "mean estimated normal force n·ĥ, final window",
    "final_force_error": "max |n·h − h_d| / h_d, final window: the force regulation",
    "final_estimate_error": "max |n·ĥ − h_d| / h_d, final window: estimate vs set point",
    "final_estimation_error": "max |n·ĥ − n·h| / h_d, final window: estimate vs true force",
    "final_tangential_estimate": "max tangential ‖ĥ_t‖, final window (a frictionless truth is 0)",
    "final_stiction_bound": "mean normal force joint stiction can hide (h_bound), final window",
    "final_model_bound": "mean normal force the model uncertainty can hide (h_model_bound), final",
    "final_noise_bound": "3 standard errors of the final window's mean n·ĥ (its autocorrelation)",
    "final_error_bound": "stiction + model + noise bounds: where mean n·h lies around mean n·ĥ",
    "slide_normal_estimation_error": "mean |n·(ĥ − h)| / h_d while the path slides",
    "slide_tangential_estimation_error": "mean ‖(ĥ − h)_t‖ / h_d while the path slides",
    "final_tangential_estimation_error": "max ‖(ĥ − h)_t‖ / h_d, final window",
    "final_joint_error": "max |q_d − q|, final window",
    "task_joint_error": "max |q_d − q| over the task",
    "final_penetration": "mean depth of the tip in the surface, final window",
    "expected_penetration": "the depth h_d / k the set point needs",
    "penetration_error": "|final_penetration − expected_penetration| / expected_penetration",
    "task_tangential_path_error": "max tangential distance of the tip from its reference, task",
    "time_to_contact": "from the task start to the first contact",
    "joint_limit_violation": "how far any joint went past its limit (0: never)",
    "peak_effort_fraction": "largest joint torque over its URDF effort limit (> 1: a real "
    "drive saturates)",
    "task_peak_force": "max n·h over the task / h_d (overshoot, bounces)",
    "free_phase_contact_force": "max ‖f‖ during the free phase (should be 0)",
    "initial_torque_error": "RMS torque error of the URDF's π on a held-out motion",
    "identified_torque_error": "RMS torque error of π̂ at the free phase's end, same motion",
    "torque_error_reduction": "initial_torque_error / identified_torque_error",
    "excited_combinations": "base combinations the free motion excites (condition 12)",
    "smallest_excitation": "smallest non-zero eigenvalue of the free motion's normalised mean(YᵀY)",
    "excitation_condition": "largest / smallest non-zero eigenvalue of that matrix",
    "final_surface_force_error": "max |n(x)·h − h_d| / h_d, final window (curved surfaces)",
    "final_normal_angle_error": "max angle of n̂ from the true normal n(x), final window",
    "final_normal_angle_error_deg": "final_normal_angle_error in degrees",
    "final_tangential_path_error": "max distance from the path along the true surface, final",
    "task_normal_angle_error": "max angle of n̂ from n(x) once in contact (NaN: no touch)",
    "task_tangential_path_error_surface": "max distance from the path along it, once in contact",
}


def normal_component(wrench: FloatArray, normal: FloatArray) -> FloatArray:
    """``n·f`` of wrenches ``[f; m]`` (N, 6) → (N,) [N]; ``normal`` (3,), or (N, 3): one
    per row (a curved surface's local normal)."""
    return _along(wrench[:, :3], normal)


def _along(vectors: FloatArray, normal: FloatArray) -> FloatArray:
    """``n·v`` per row of ``vectors`` (N, 3) (``normal`` (3,) or (N, 3))."""
    return np.einsum("ij,ij->i", vectors, normal) if normal.ndim == 2 else vectors @ normal


def depths(contact: Surface, points: FloatArray) -> FloatArray:
    """Signed depth of each point below the undeformed surface (T,) [m], > 0 inside: a
    plane's in one product, a curved surface's point by point (its own ``penetration``)."""
    if isinstance(contact, ContactPlane):
        return np.asarray((points - contact.point) @ contact.normal)
    return np.array([contact.penetration(x) for x in points])


def true_normals(log: Log, scenario: Scenario) -> FloatArray:
    """The true surface's normal at the tip of each row: (3,) for a plane (the same
    everywhere), (N, 3) for a curved surface (its local normal at ``x``), so the contact
    metrics measure forces along the normal where the tip is, not at the apex."""
    contact = scenario.task.contact
    if isinstance(contact, ContactPlane):
        return np.asarray(contact.normal)
    return np.array([contact.normal_at(x) for x in log.x])


def _rows(normal: FloatArray, rows: np.ndarray) -> FloatArray:
    """``normal`` at the selected rows (a per-row array), or the one normal of a plane."""
    return normal[rows] if normal.ndim == 2 else normal


def _tangential(vectors: FloatArray, normal: FloatArray) -> FloatArray:
    """``v − (n·v) n`` per row (``normal`` (3,) or (N, 3))."""
    return vectors - _along(vectors, normal)[:, None] * normal


def tangential_norm(wrench: FloatArray, normal: FloatArray) -> FloatArray:
    """``‖f − (n·f) n‖`` of wrenches (N, 6) → (N,) [N] (``normal`` (3,) or (N, 3))."""
    return np.linalg.norm(_tangential(wrench[:, :3], normal), axis=1)


def window_mean_bound(values: FloatArray) -> float:
    """Three standard errors of the mean of a noisy, correlated series [its unit].

    ``Var(mean) = (σ² / N) (1 + 2 Σ_k (1 − k/N) ρ_k)``, the autocorrelation ``ρ_k`` of the
    series (its mean removed) summed until it first drops below zero (the initial positive
    sequence): an estimate filters its noise, so successive samples are far from
    independent (the paper arm's force loop settles in 0.25 s, a quarter of the window).
    """
    series = np.asarray(values, dtype=float)
    n = series.size
    if n < 2:
        return 0.0
    centred = series - series.mean()
    variance = float(centred @ centred) / n
    if variance == 0.0:
        return 0.0
    spectrum = np.fft.rfft(centred, 2 * n)
    correlation = np.fft.irfft(spectrum * np.conj(spectrum))[:n] / (variance * n)
    negative = np.flatnonzero(correlation < 0.0)
    lags = np.arange(1, negative[0] if negative.size else n)
    factor = 1.0 + 2.0 * float(np.sum((1.0 - lags / n) * correlation[lags]))
    return float(3.0 * np.sqrt(variance * max(factor, 1.0) / n))


def contact_metrics(log: Log, scenario: Scenario) -> dict[str, float]:
    """Force, estimation and tracking metrics of a contact task.

    Keys (forces [N], positions [m], angles [rad], times [s]):
        ``final_normal_force``, ``final_normal_estimate`` (means over the final window);
        ``final_force_error`` / ``final_estimate_error``: max ``|n·h − h_d|`` and
        ``|n·ĥ − h_d|`` over the window, relative to ``h_d``;
        ``final_estimation_error``: max ``|n·ĥ − n·h|`` relative to ``h_d``;
        ``final_tangential_estimate``: max tangential ``‖ĥ‖``;
        ``final_stiction_bound``: mean normal ``h_bound`` (what joint stiction can hide) [N];
        ``final_model_bound``: mean normal ``h_model_bound`` (what the model's uncertainty
        can hide) [N]; ``final_noise_bound``: :func:`window_mean_bound` of ``n·ĥ`` [N];
        ``final_error_bound``: the three summed, where the window's mean true force lies
        around the mean estimate;
        ``slide_normal_estimation_error``, ``slide_tangential_estimation_error``: mean
        ``|n·(ĥ − h)|`` and ``‖(ĥ − h)_t‖`` while the path slides (relative to ``h_d``);
        ``final_tangential_estimation_error``: max ``‖(ĥ − h)_t‖`` over the final window
        (with surface friction, ``h_t`` is the friction force);
        ``final_joint_error``: max ``|q_d − q|``; ``task_joint_error``: the same over the task;
        ``final_penetration`` (mean) and ``penetration_error`` relative to ``h_d / k``;
        ``task_tangential_path_error``: max tangential distance of the tip from its reference;
        ``time_to_contact``: from the task start to the first contact;
        ``joint_limit_violation``: how far the arm went past a joint limit (0: never) [rad];
        ``peak_effort_fraction``: :func:`peak_effort_fraction`'s share;
        ``free_phase_contact_force``: max ``‖f‖`` during the free phase (should be 0);
        ``task_peak_force``: max ``n·h`` over the task, relative to ``h_d`` (an overshoot or
        a bouncing contact shows here, not in the final window).
    """
    normal, desired = true_normals(log, scenario), scenario.task.desired_force
    final = log.t >= log.t[-1] - scenario.task.window + 0.5 * scenario.dt
    task = log.t >= scenario.free_duration - 0.5 * scenario.dt
    h_n = normal_component(log.h, normal)
    h_hat_n = normal_component(log.h_hat, normal)
    scale = desired if desired > 0 else 1.0
    contact = scenario.task.contact
    penetration = depths(contact, log.x)
    expected_depth = scenario.task.contact.equilibrium_depth(desired)
    tangential_offset = _tangential(log.x - log.x_d, normal)
    joint_error = np.abs(joint_errors(log, scenario))
    touching = np.flatnonzero(task & (h_n > 0))
    stiction, model = (
        float(np.mean(normal_component(np.abs(bound[final]), np.abs(_rows(normal, final)))))
        for bound in (log.h_bound, log.h_model_bound)
    )
    noise = window_mean_bound(h_hat_n[final])
    return {
        "final_normal_force": float(h_n[final].mean()),
        "final_normal_estimate": float(h_hat_n[final].mean()),
        "final_force_error": float(np.max(np.abs(h_n[final] - desired)) / scale),
        "final_estimate_error": float(np.max(np.abs(h_hat_n[final] - desired)) / scale),
        "final_estimation_error": float(np.max(np.abs(h_hat_n[final] - h_n[final])) / scale),
        "final_tangential_estimate": float(
            np.max(tangential_norm(log.h_hat[final], _rows(normal, final)))
        ),
        "final_stiction_bound": stiction,
        "final_model_bound": model,
        "final_noise_bound": noise,
        "final_error_bound": stiction + model + noise,
        **_sliding_metrics(log, scenario, final, scale),
        "final_joint_error": float(np.max(joint_error[final])),
        "task_joint_error": float(np.max(joint_error[task])),
        "final_penetration": float(penetration[final].mean()),
        "expected_penetration": float(expected_depth),
        "penetration_error": float(
            abs(penetration[final].mean() - expected_depth) / max(expected_depth, 1e-12)
        ),
        "task_tangential_path_error": float(
            np.max(np.linalg.norm(tangential_offset[task], axis=1))
        ),
        "time_to_contact": float(log.t[touching[0]] - scenario.free_duration)
        if touching.size
        else float("nan"),
        "joint_limit_violation": joint_limit_violation(log, scenario),
        "peak_effort_fraction": peak_effort_fraction(log, scenario)[0],
        "task_peak_force": float(np.max(h_n[task], initial=0.0)) / scale,
        "free_phase_contact_force": float(
            np.max(np.linalg.norm(log.h[~task, :3], axis=1)) if np.any(~task) else 0.0
        ),
    }


def joint_errors(log: Log, scenario: Scenario) -> FloatArray:
    """``q̃ = q_d ⊖ q`` per step, (N, nv) [rad] (``pin.difference`` on continuous joints)."""
    robot = scenario.robot
    if robot.nq == robot.nv:
        return log.q_d - log.q
    return np.array(
        [pin.difference(robot.model, q, q_d) for q, q_d in zip(log.q, log.q_d, strict=True)]
    )


def joint_limit_violation(log: Log, scenario: Scenario) -> float:
    """Largest excursion of a single-coordinate joint beyond its URDF limits [rad or m]
    (a URDF's empty range, ``lower == upper``, is no limit: the double pendulum's joints)."""
    model = scenario.plant_model.model
    worst = 0.0
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if joint.nq != 1:
            continue  # continuous joints (cos, sin) have no position limit
        i = joint.idx_q
        lower, upper = model.lowerPositionLimit[i], model.upperPositionLimit[i]
        if upper - lower > 1e9 or not upper > lower:
            continue
        worst = max(worst, float(np.max(lower - log.q[:, i])), float(np.max(log.q[:, i] - upper)))
    return max(worst, 0.0)


def peak_effort_fraction(log: Log, scenario: Scenario) -> tuple[float, str]:
    """The largest ``|τ_j| / effortLimit_j`` of the run (the commanded torque; joints with a
    URDF limit of 0 have none) and the joint it was on (``""`` if no joint has a limit).
    Above 1, a real drive saturates where the simulation delivered the torque."""
    effort = np.asarray(scenario.robot.model.effortLimit, dtype=float)
    limited = effort > 0
    if not np.any(limited) or log.tau.size == 0:
        return 0.0, ""
    share = np.max(np.abs(log.tau[:, limited]), axis=0) / effort[limited]
    j = int(np.argmax(share))
    return float(share[j]), scenario.robot.joint_names[int(np.flatnonzero(limited)[j])]


def estimator_metrics(
    log: Log, scenario: Scenario, estimate: str = "h_hat", band: float = 0.05
) -> dict[str, float]:
    """How well one estimate of the contact force follows the true one, over the task.

    Args:
        log: A run.
        scenario: Its scenario.
        estimate: The log's estimate to judge: ``"h_hat"`` (the adaptive law) or
            ``"h_observer"`` (the momentum observer).
        band: Settling band, as a fraction of ``h_d``.

    Returns:
        ``steady_state_error``: ``mean |n·(ĥ − h)|`` over the final window, relative to
        ``h_d``; ``tangential_error``: mean tangential ``‖ĥ − h‖`` there [N];
        ``settling_time``: from the first contact until ``|n·(ĥ − h)|`` stays within
        ``band · h_d`` [s] (NaN if it never does); ``rms_error``: RMS of ``n·(ĥ − h)`` over
        the task after first contact, relative to ``h_d``.
    """
    if estimate not in ("h_hat", "h_observer"):
        raise InvalidArgument("estimate", "'h_hat' or 'h_observer'", repr(estimate))
    values = getattr(log, estimate)
    if not np.all(np.isfinite(values)):
        raise InvalidArgument(estimate, "a logged estimate (run with observer_gain)", "NaN")
    normal, desired = scenario.task.contact.normal, scenario.task.desired_force
    error = normal_component(values - log.h, normal)
    final = log.t >= log.t[-1] - scenario.task.window + 0.5 * scenario.dt
    touching = np.flatnonzero(
        (normal_component(log.h, normal) > 0) & (log.t >= scenario.free_duration)
    )
    settling, rms = float("nan"), float("nan")
    if touching.size:
        first = touching[0]
        outside = np.flatnonzero(np.abs(error[first:]) > band * desired)
        if outside.size == 0:
            settling = 0.0
        elif first + outside[-1] + 1 < len(log.t):
            settling = float(log.t[first + outside[-1] + 1] - log.t[first])
        rms = float(np.sqrt(np.mean(error[first:] ** 2)) / desired)
    return {
        "steady_state_error": float(np.mean(np.abs(error[final])) / desired),
        "tangential_error": float(np.mean(tangential_norm(values[final] - log.h[final], normal))),
        "settling_time": settling,
        "rms_error": rms,
    }


def all_metrics(log: Log, scenario: Scenario) -> dict[str, Any]:
    """Contact and identification metrics together, with the run's identity (and, with
    a normal estimate or a curved surface, :func:`~.surface_metrics.surface_metrics`)."""
    surface: dict[str, float] = {}
    if scenario.task.normal_estimation is not None or not isinstance(
        scenario.task.contact, ContactPlane
    ):
        surface = surface_metrics(log, scenario)
    return {
        "scenario": scenario.name,
        "robot": scenario.robot.name,
        "desired_force": scenario.task.desired_force,
        "contact_stiffness": scenario.task.contact.stiffness,
        **contact_metrics(log, scenario),
        **identification_metrics(log, scenario),
        **surface,
    }


def _sliding_metrics(
    log: Log, scenario: Scenario, final: np.ndarray, scale: float
) -> dict[str, float]:
    """The estimate's errors while the path slides and, tangentially, in the hold."""
    normal, path = true_normals(log, scenario), scenario.task.path
    task_time = log.t - scenario.free_duration
    sliding = (task_time > path.delay) & (task_time < path.delay + path.duration)
    error = log.h_hat[:, :3] - log.h[:, :3]
    along = normal_component(error, normal)
    tangential = np.linalg.norm(_tangential(error, normal), axis=1)

    def mean(values: np.ndarray) -> float:
        return float(np.mean(values[sliding])) / scale if np.any(sliding) else 0.0

    return {
        "slide_normal_estimation_error": mean(np.abs(along)),
        "slide_tangential_estimation_error": mean(tangential),
        "final_tangential_estimation_error": float(np.max(tangential[final])) / scale,
    }
