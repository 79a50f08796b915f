"""Figures of a run, after the paper's Figs. 2–5 (matplotlib, no display needed)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from .._validation import FloatArray, output_file
from ..dynamics.base_parameters import BaseParameters
from ..dynamics.layout import body_names
from ..dynamics.regressor import Regressor
from ..simulation import Log, Scenario
from .metrics import depths, joint_errors, normal_component, true_normals
from .surface_metrics import normal_angle_error


def _task_time(log: Log, scenario: Scenario) -> np.ndarray:
    return log.t - scenario.free_duration


def _tangent(scenario: Scenario) -> np.ndarray:
    """Unit direction of the path in the surface (the tangential axis of Figs. 3 and 5)."""
    n = scenario.task.contact.normal
    direction = scenario.task.path.end - scenario.task.path.start
    direction = direction - (direction @ n) * n
    norm = np.linalg.norm(direction)
    if norm < 1e-12:
        helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        direction = helper - (helper @ n) * n
        norm = np.linalg.norm(direction)
    return direction / norm


def normal_force_figure(log: Log, scenario: Scenario) -> Figure:
    """Fig. 2: normal contact force, true and estimated (with its stiction band where the
    arm has Coulomb friction, and its model bound where one is known), and the set point;
    along the true surface's normal at the tip (a curved surface's local one)."""
    n = true_normals(log, scenario)
    t = _task_time(log, scenario)
    fig, ax = plt.subplots(figsize=(7, 3.6), layout="constrained")
    true = normal_component(log.h, n)
    ax.plot(t, true, label="true $n^T h$", lw=2)
    estimate = normal_component(log.h_hat, n)
    ax.plot(t, estimate, "--", label=r"estimated $n^T \hat h$", lw=1.6)
    # The axes fit the forces; a band wider than them (the drives' bound on the paper
    # arm: ±43 N about 0.8 N) is cut, and its label says how wide it is.
    low, high = _force_range(true, estimate, scenario.task.desired_force)
    stiction = normal_component(np.abs(log.h_bound), np.abs(n))
    total = stiction + normal_component(np.abs(log.h_model_bound), np.abs(n))
    if np.any(stiction > 0):
        ax.fill_between(
            t,
            estimate - stiction,
            estimate + stiction,
            alpha=0.2,
            label="stiction ambiguity" + _cut(estimate, stiction, low, high),
        )
    if np.any(total > stiction):
        label = "model and drives bound (3σ)" + (" + stiction" if np.any(stiction > 0) else "")
        label += _cut(estimate, total, low, high)
        ax.fill_between(t, estimate - total, estimate + total, alpha=0.12, label=label)
    ax.axhline(scenario.task.desired_force, color="k", lw=0.8, ls=":", label="desired $h_d$")
    ax.set_ylim(low, high)
    ax.set(
        xlabel="time from task start [s]",
        ylabel="normal force [N]",
        title=f"{scenario.name}: normal contact force (Fig. 2)",
    )
    ax.set_xlim(0.0, t[-1])
    ax.legend(loc="lower right")
    ax.grid(alpha=0.3)
    return fig


def _force_range(true: FloatArray, estimate: FloatArray, desired: float) -> tuple[float, float]:
    """Fig. 2's force axis [N]: the true and estimated forces, 0 and the set point, with a
    tenth of their span (at least a tenth of the set point) on either side."""
    finite = np.concatenate([true[np.isfinite(true)], estimate[np.isfinite(estimate)]])
    low = min(0.0, desired, float(finite.min()) if finite.size else 0.0)
    high = max(0.0, desired, float(finite.max()) if finite.size else desired)
    pad = max(0.1 * (high - low), 0.1 * abs(desired), 1e-9)
    return low - pad, high + pad


def _cut(estimate: FloatArray, width: FloatArray, low: float, high: float) -> str:
    """`` (±W N, cut by the axes)`` when the band ``estimate ± width`` leaves them."""
    if np.any(estimate - width < low) or np.any(estimate + width > high):
        return f" (±{float(np.max(width)):.3g} N, cut by the axes)"
    return ""


def tangential_force_figure(log: Log, scenario: Scenario) -> Figure:
    """Fig. 3: contact force along the surface, true and estimated."""
    tangent = _tangent(scenario)
    t = _task_time(log, scenario)
    fig, ax = plt.subplots(figsize=(7, 3.6), layout="constrained")
    ax.plot(t, log.h[:, :3] @ tangent, label="true", lw=2)
    ax.plot(t, log.h_hat[:, :3] @ tangent, "--", label="estimated", lw=1.6)
    ax.set(
        xlabel="time from task start [s]",
        ylabel="tangential force [N]",
        title=f"{scenario.name}: force along the surface (Fig. 3)",
    )
    ax.set_xlim(0.0, t[-1])
    ax.legend()
    ax.grid(alpha=0.3)
    return fig


def _joint_units(scenario: Scenario) -> list[str]:
    """Each velocity coordinate's unit: [m] for a prismatic joint, else [rad]."""
    return ["m" if linear else "rad" for linear in scenario.robot.prismatic]


def joint_error_figure(log: Log, scenario: Scenario) -> Figure:
    """Fig. 4: joint tracking errors ``q_d − q`` (each joint in its unit: [rad], or [m] for
    a prismatic joint), against the time from the task's start as the other figures. A run
    with a free phase (at negative times) gets a second panel with the contact task alone,
    which would otherwise be squeezed into the end of a long identification."""
    two_phase = scenario.free_duration > 0
    fig, axes = plt.subplots(
        2 if two_phase else 1, 1, figsize=(7, 6.0 if two_phase else 3.6), layout="constrained"
    )
    panels = list(np.atleast_1d(axes))
    error = joint_errors(log, scenario)
    units = _joint_units(scenario)
    names = scenario.robot.joint_names
    task = log.t >= scenario.free_duration - 0.5 * scenario.dt
    selections: list[np.ndarray] = [np.ones(log.t.shape, dtype=bool), task]
    t = _task_time(log, scenario)  # as Figs. 2, 3 and 5: an identification is at t < 0
    for panel, rows in zip(panels, selections[: len(panels)], strict=True):
        for j in range(error.shape[1]):
            label = f"{names[j] if j < len(names) else j + 1} [{units[j]}]"
            panel.plot(t[rows], error[rows, j], label=label)
        panel.grid(alpha=0.3)
        panel.set(xlabel="time from task start [s]")
    unit = "rad" if set(units) == {"rad"} else "rad or m"
    panels[0].set(
        ylabel=rf"$\tilde q$ [{unit}]", title=f"{scenario.name}: joint tracking errors (Fig. 4)"
    )
    if two_phase:
        panels[0].axvline(0.0, color="k", lw=0.8, ls=":", label="task starts")
        panels[1].set(ylabel=rf"$\tilde q$ [{unit}]", title="contact task")
    # Outside the axes, on the right: with 8 to 13 joints a legend inside hid the curves.
    fig.legend(
        *panels[0].get_legend_handles_labels(),
        loc="outside right upper",
        fontsize="small",
        ncol=1 if error.shape[1] <= 10 else 2,
    )
    return fig


def trajectory_figure(log: Log, scenario: Scenario) -> Figure:
    """Fig. 5: tip motion, normal (the depth below the undeformed surface, a curved one's
    own; the reference with the force-loop correction) and tangential."""
    tangent = _tangent(scenario)
    t = _task_time(log, scenario)
    task = t >= 0
    x0 = scenario.task.contact.point
    depth = depths(scenario.task.contact, log.x)
    depth_d = depths(scenario.task.contact, log.x_d)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 5.4), sharex=True, layout="constrained")
    top.plot(t[task], 1e3 * depth[task], label="tip", lw=2)
    top.plot(t[task], 1e3 * depth_d[task], "--", label="reference incl. force loop", lw=1.6)
    top.axhline(
        1e3 * scenario.task.contact.equilibrium_depth(scenario.task.desired_force),
        color="k",
        lw=0.8,
        ls=":",
        label="$h_d / k$",
    )
    top.axhline(0.0, color="0.5", lw=0.8)
    top.set(ylabel="depth into surface [mm]", title=f"{scenario.name}: tip trajectory (Fig. 5)")
    top.legend(fontsize="small")
    top.grid(alpha=0.3)
    bottom.plot(t[task], (log.x[task] - x0) @ tangent, label="tip", lw=2)
    bottom.plot(t[task], (log.x_d[task] - x0) @ tangent, "--", label="reference", lw=1.6)
    bottom.set(xlabel="time from task start [s]", ylabel="along the surface [m]")
    bottom.legend(fontsize="small")
    bottom.grid(alpha=0.3)
    return fig


def comparison_figure(runs: dict[str, tuple[Log, Scenario]]) -> Figure:
    """Normal force estimate against the true force, for several runs of one task."""
    fig, ax = plt.subplots(figsize=(7, 3.8), layout="constrained")
    for i, (label, (log, scenario)) in enumerate(runs.items()):
        n = scenario.task.contact.normal
        t = _task_time(log, scenario)
        task = t >= 0
        color = f"C{i}"
        ax.plot(
            t[task], normal_component(log.h, n)[task], color=color, lw=2, label=f"{label}: true"
        )
        ax.plot(
            t[task],
            normal_component(log.h_hat, n)[task],
            "--",
            color=color,
            lw=1.4,
            label=f"{label}: estimated",
        )
    first = next(iter(runs.values()))[1]
    ax.axhline(first.task.desired_force, color="k", lw=0.8, ls=":", label="desired")
    ax.set(
        xlabel="time from task start [s]",
        ylabel="normal force [N]",
        title="normal force: true (solid) and estimated (dashed)",
    )
    ax.legend(fontsize="x-small", ncol=2)
    ax.grid(alpha=0.3)
    return fig


def excitation_figure(log: Log, scenario: Scenario) -> Figure:
    """The excitation monitor against time (needs ``excitation_window``): the smallest
    normalised eigenvalue and the condition number of the windowed (12), over ``Y_a``'s
    columns (the parameters and the wrench), and the smallest eigenvalue of (18), over the
    wrench's alone; below, the rank of each. The rank of (12) counts the wrench components
    too: ``excited_combinations`` in ``metrics.json`` counts the parameters' alone."""
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8.5, 5), sharex=True, layout="constrained")
    t = _task_time(log, scenario)
    top.semilogy(t, log.excitation[:, 1], "C0", label=r"(12), $Y_a$: smallest eigenvalue")
    top.semilogy(t, log.excitation[:, 2], "C0--", lw=0.8, label=r"(12), $Y_a$: condition")
    top.semilogy(t, log.wrench_excitation[:, 1], "C1", label=r"(18), $S J$: smallest eigenvalue")
    top.set_ylabel("normalised")
    top.grid(alpha=0.3)
    bottom.plot(t, log.excitation[:, 0], "C0", label=r"(12): parameters + wrench")
    bottom.plot(t, log.wrench_excitation[:, 0], "C1", label="(18): wrench components")
    bottom.set(ylabel="excited combinations", xlabel="time from task start [s]")
    bottom.grid(alpha=0.3)
    if scenario.identification.free_motion is not None:
        for axis in (top, bottom):
            end = scenario.identification.free_motion.duration - scenario.free_duration
            axis.axvline(end, color="0.5", ls=":", lw=1, label="free motion ends")
    # Outside the axes: inside, the legend covered the curves.
    for axis in (top, bottom):
        axis.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)
    fig.suptitle(
        f"{scenario.name}: persistent excitation (window {scenario.estimation.excitation_window} s)"
    )
    return fig


def normal_angle_figure(log: Log, scenario: Scenario) -> Figure:
    """The normal estimate: the angle between ``n̂`` and the true surface's
    normal at the tip, against time, with the 2° target."""
    t = _task_time(log, scenario)
    angle = np.degrees(normal_angle_error(scenario.task.contact, log.x, log.n_hat))
    fig, ax = plt.subplots(figsize=(7, 3.6), layout="constrained")
    ax.semilogy(t, np.maximum(angle, 1e-4), lw=1.8, label=r"$\angle(\hat n, n)$")
    ax.axhline(2.0, color="k", lw=0.8, ls=":", label="2° target")
    path = scenario.task.path
    ax.axvspan(path.delay, path.delay + path.duration, color="0.9", label="path moves")
    ax.set(
        xlabel="time from task start [s]",
        ylabel="normal angle error [°]",
        title=f"{scenario.name}: estimated contact normal",
    )
    ax.set_xlim(0.0, t[-1])
    ax.legend(loc="upper right")
    ax.grid(alpha=0.3, which="both")
    return fig


def parameters_figure(log: Log, scenario: Scenario) -> Figure:
    """``π̂(t)`` against the plant's true parameters (its payload included): each body's
    mass [kg] (the truth dashed, in the same colour), and below the relative error
    ``|β̂ − β| / |β|`` of each base parameter ``β = E π`` (the combinations a motion can
    identify; the other parameters no motion shows), with their median and maximum; a
    ``|β|`` under 1e-3 of the largest is measured against that."""
    regressor = Regressor(scenario.robot)
    truth = regressor.parameters_of(scenario.plant_model.model)
    t = _task_time(log, scenario)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8.5, 6), sharex=True, layout="constrained")
    for b, name in enumerate(body_names(scenario.robot.model)):
        (line,) = top.plot(t, log.theta_hat[:, 10 * b], lw=1.4, label=name)
        top.axhline(truth[10 * b], color=line.get_color(), ls="--", lw=0.8)
    top.set(
        ylabel="mass [kg]",
        title=f"{scenario.name}: estimated masses (dashed: true; not each one identifiable)",
    )
    top.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize="small")
    top.grid(alpha=0.3)
    matrix = BaseParameters.of(regressor).matrix
    beta = matrix @ truth
    scale = np.maximum(np.abs(beta), 1e-3 * np.max(np.abs(beta)))
    error = np.maximum(np.abs(log.theta_hat @ matrix.T - beta) / scale, 1e-12)
    bottom.semilogy(t, error, color="0.6", lw=0.5)
    bottom.semilogy(t, np.median(error, axis=1), "C0", lw=1.8, label="median")
    bottom.semilogy(t, np.max(error, axis=1), "C3", lw=1.4, label="largest")
    bottom.set(
        xlabel="time from task start [s]",
        ylabel=r"$|\hat\beta - \beta| / |\beta|$",
        title=f"the {matrix.shape[0]} base parameters: what a motion determines",
    )
    bottom.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize="small")
    bottom.grid(alpha=0.3, which="both")
    return fig


FIGURES = {
    "fig2_normal_force": normal_force_figure,
    "fig3_tangential_force": tangential_force_figure,
    "fig4_joint_errors": joint_error_figure,
    "fig5_trajectory": trajectory_figure,
}


def save_figures(log: Log, scenario: Scenario, directory: str | Path) -> list[Path]:
    """Write Figs. 2–5 of a run (and the excitation figure when the run has a monitor, the
    normal's angle error when it estimates the normal, the parameters against the truth
    when ``π̂`` changed) as PNG files into ``directory``; return their paths."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    figures = dict(FIGURES)
    if not np.all(np.isnan(log.excitation)):
        figures["excitation"] = excitation_figure
    if scenario.task.normal_estimation is not None:
        figures["normal_angle_error"] = normal_angle_figure
    if np.any(log.theta_hat[-1] != log.theta_hat[0]):  # the run adapted or fitted π̂
        figures["parameters"] = parameters_figure
    for name, make in figures.items():
        fig = make(log, scenario)
        path = directory / f"{name}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


def save_comparison(runs: dict[str, tuple[Log, Scenario]], path: str | Path) -> Path:
    """Write :func:`comparison_figure` to ``path``."""
    path = output_file("path", path)
    fig = comparison_figure(runs)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
