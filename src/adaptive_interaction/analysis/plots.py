"""Figures of a run, after the paper's Figs. 2–5 (matplotlib, no display needed)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from .._validation import output_file
from ..simulation import Log, Scenario
from .metrics import joint_errors, normal_component, true_normals
from .surface_metrics import normal_angle_error


def _task_time(log: Log, scenario: Scenario) -> np.ndarray:
    return log.t - scenario.free_duration


def _tangent(scenario: Scenario) -> np.ndarray:
    """Unit direction of the path in the surface (the tangential axis of Figs. 3 and 5)."""
    n = scenario.contact.normal
    direction = scenario.path.end - scenario.path.start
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
    ax.plot(t, normal_component(log.h, n), label="true $n^T h$", lw=2)
    estimate = normal_component(log.h_hat, n)
    ax.plot(t, estimate, "--", label=r"estimated $n^T \hat h$", lw=1.6)
    stiction = normal_component(np.abs(log.h_bound), np.abs(n))
    total = stiction + normal_component(np.abs(log.h_model_bound), np.abs(n))
    if np.any(stiction > 0):
        ax.fill_between(
            t, estimate - stiction, estimate + stiction, alpha=0.2, label="stiction ambiguity"
        )
    if np.any(total > stiction):
        label = "model bound (3σ)" + (" + stiction" if np.any(stiction > 0) else "")
        ax.fill_between(t, estimate - total, estimate + total, alpha=0.12, label=label)
    ax.axhline(scenario.desired_force, color="k", lw=0.8, ls=":", label="desired $h_d$")
    ax.set(
        xlabel="time from task start [s]",
        ylabel="normal force [N]",
        title=f"{scenario.name}: normal contact force (Fig. 2)",
    )
    ax.set_xlim(0.0, t[-1])
    ax.legend(loc="lower right")
    ax.grid(alpha=0.3)
    return fig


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
    model = scenario.robot.model
    units = ["rad"] * model.nv
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if "Prismatic" in joint.shortname() or joint.shortname().startswith("JointModelP"):
            units[joint.idx_v : joint.idx_v + joint.nv] = ["m"] * joint.nv
    return units


def joint_error_figure(log: Log, scenario: Scenario) -> Figure:
    """Fig. 4: joint tracking errors ``q_d − q`` (each joint in its unit: [rad], or [m] for
    a prismatic joint). A run with a free phase gets a second panel with the contact task
    alone, which would otherwise be squeezed into the end of a long identification."""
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
    for panel, rows in zip(panels, selections[: len(panels)], strict=True):
        for j in range(error.shape[1]):
            label = f"{names[j] if j < len(names) else j + 1} [{units[j]}]"
            panel.plot(log.t[rows], error[rows, j], label=label)
        panel.grid(alpha=0.3)
    unit = "rad" if set(units) == {"rad"} else "rad or m"
    panels[0].set(
        xlabel="time from the run's start [s]",
        ylabel=rf"$\tilde q$ [{unit}]",
        title=f"{scenario.name}: joint tracking errors (Fig. 4)",
    )
    if two_phase:
        panels[0].axvline(scenario.free_duration, color="k", lw=0.8, ls=":", label="task starts")
        panels[1].set(xlabel="time [s]", ylabel=rf"$\tilde q$ [{unit}]", title="contact task")
    # Outside the axes, on the right: with 8 to 13 joints a legend inside hid the curves.
    fig.legend(
        *panels[0].get_legend_handles_labels(),
        loc="outside right upper",
        fontsize="small",
        ncol=1 if error.shape[1] <= 10 else 2,
    )
    return fig


def trajectory_figure(log: Log, scenario: Scenario) -> Figure:
    """Fig. 5: tip motion, normal (with the force-loop correction) and tangential."""
    n = scenario.contact.normal
    tangent = _tangent(scenario)
    t = _task_time(log, scenario)
    task = t >= 0
    x0 = scenario.contact.point
    depth = (log.x - x0) @ n
    depth_d = (log.x_d - x0) @ n
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 5.4), sharex=True, layout="constrained")
    top.plot(t[task], 1e3 * depth[task], label="tip", lw=2)
    top.plot(t[task], 1e3 * depth_d[task], "--", label="reference incl. force loop", lw=1.6)
    top.axhline(
        1e3 * scenario.contact.equilibrium_depth(scenario.desired_force),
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
        n = scenario.contact.normal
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
    ax.axhline(first.desired_force, color="k", lw=0.8, ls=":", label="desired")
    ax.set(
        xlabel="time from task start [s]",
        ylabel="normal force [N]",
        title="normal force: true (solid) and estimated (dashed)",
    )
    ax.legend(fontsize="x-small", ncol=2)
    ax.grid(alpha=0.3)
    return fig


def excitation_figure(log: Log, scenario: Scenario) -> Figure:
    """The excitation monitor: smallest normalised eigenvalue and condition number of the
    windowed (12) and (18), and the rank of (12), against time (needs
    ``excitation_window``)."""
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    top.semilogy(log.t, log.excitation[:, 1], "C0", label="(12) smallest eigenvalue")
    top.semilogy(log.t, log.wrench_excitation[:, 1], "C1", label="(18) smallest eigenvalue")
    top.semilogy(log.t, log.excitation[:, 2], "C0--", lw=0.8, label="(12) condition")
    top.set_ylabel("normalised")
    top.legend(fontsize=8)
    top.grid(alpha=0.3)
    bottom.plot(log.t, log.excitation[:, 0], "C0")
    bottom.set_ylabel("excited combinations (12)")
    bottom.set_xlabel("t [s]")
    bottom.grid(alpha=0.3)
    if scenario.free_motion is not None:
        for axis in (top, bottom):
            axis.axvline(scenario.free_motion.duration, color="0.5", ls=":", lw=1)
    fig.suptitle(f"{scenario.name}: persistent excitation (window {scenario.excitation_window} s)")
    fig.tight_layout()
    return fig


def normal_angle_figure(log: Log, scenario: Scenario) -> Figure:
    """The normal estimate (issue #15): the angle between ``n̂`` and the true surface's
    normal at the tip, against time, with the 2° target."""
    t = _task_time(log, scenario)
    angle = np.degrees(normal_angle_error(scenario.contact, log.x, log.n_hat))
    fig, ax = plt.subplots(figsize=(7, 3.6), layout="constrained")
    ax.semilogy(t, np.maximum(angle, 1e-4), lw=1.8, label=r"$\angle(\hat n, n)$")
    ax.axhline(2.0, color="k", lw=0.8, ls=":", label="2° target")
    path = scenario.path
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


FIGURES = {
    "fig2_normal_force": normal_force_figure,
    "fig3_tangential_force": tangential_force_figure,
    "fig4_joint_errors": joint_error_figure,
    "fig5_trajectory": trajectory_figure,
}


def save_figures(log: Log, scenario: Scenario, directory: str | Path) -> list[Path]:
    """Write Figs. 2–5 of a run (and the excitation figure when the run has a monitor, the
    normal's angle error when it estimates the normal) as PNG files into ``directory``;
    return their paths."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    figures = dict(FIGURES)
    if not np.all(np.isnan(log.excitation)):
        figures["excitation"] = excitation_figure
    if scenario.normal_estimation is not None:
        figures["normal_angle_error"] = normal_angle_figure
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
