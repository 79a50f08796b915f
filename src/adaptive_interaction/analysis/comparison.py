"""The adaptive estimate of the contact force against the generalized-momentum observer.

Both run on the same simulated run, on the same (controller's) Pinocchio model and the
same measurements; the observer only estimates (:class:`~adaptive_interaction.estimation.observer.
MomentumObserver`), the adaptive controller estimates and controls. The conditions:

* ``exact model``: the scenario as it is;
* ``unknown payload``: the plant carries a point mass at the tip whose weight is 25 % of
  ``h_d`` and which neither estimator's model has (a model error both see alike);
* ``sensor noise``: encoder resolution 1e-5 rad and velocity noise 1e-3 rad/s;
* ``noise + delay``: the same and one control period of measurement delay.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .._validation import output_file, positive_scalar
from ..errors import InvalidArgument
from ..simulation import Log, Scenario, simulate
from ..simulation.faults import Faults
from .metrics import estimator_metrics, normal_component

#: Gain ``K_O`` of the observer in the comparison [1/s]: a 20 ms time constant, about the
#: adaptive estimate's own response time in the paper scenario.
OBSERVER_GAIN = 50.0


def conditions(scenario: Scenario, observer_gain: float = OBSERVER_GAIN) -> dict[str, Scenario]:
    """The scenario under each condition of the comparison, with the observer on."""
    if not isinstance(scenario, Scenario):
        raise InvalidArgument("scenario", "a Scenario", type(scenario).__name__)
    observer_gain = positive_scalar("observer_gain", observer_gain)
    base = scenario.replace(observer_gain=observer_gain)
    payload = 0.25 * scenario.task.desired_force / scenario.plant_model.gravity_magnitude
    noise = {"encoder_resolution": 1e-5, "velocity_noise": 1e-3, "seed": 1}
    if scenario.robot.nq != scenario.robot.nv:
        noise["encoder_resolution"] = 0.0
    return {
        "exact model": base,
        "unknown payload": base.replace(plant_robot=scenario.plant_model.with_payload(payload)),
        "sensor noise": base.replace(**noise),
        "noise + delay": base.replace(**noise, faults=Faults(measurement_delay=1)),
    }


def compare_estimators(
    scenario: Scenario, observer_gain: float = OBSERVER_GAIN
) -> tuple[dict[str, dict[str, dict[str, float]]], dict[str, Log]]:
    """Run every condition; return ``{condition: {estimator: metrics}}`` and the logs.

    The estimators are ``"adaptive"`` (``ĥ`` of law (15)) and ``"momentum observer"``;
    the metrics are :func:`~adaptive_interaction.analysis.metrics.estimator_metrics`.
    """
    results: dict[str, dict[str, dict[str, float]]] = {}
    logs: dict[str, Log] = {}
    for label, variant in conditions(scenario, observer_gain).items():
        log = simulate(variant)
        logs[label] = log
        results[label] = {
            "adaptive": estimator_metrics(log, variant, "h_hat"),
            "momentum observer": estimator_metrics(log, variant, "h_observer"),
        }
    return results, logs


def comparison_table(results: dict[str, dict[str, dict[str, float]]]) -> str:
    """The results as a Markdown table (errors in % of ``h_d``, times in s)."""
    lines = [
        "| condition | estimator | steady-state error | RMS error | settling (5 %) |",
        "| --- | --- | --- | --- | --- |",
    ]
    for label, by_estimator in results.items():
        for name, metrics in by_estimator.items():
            settling = metrics["settling_time"]
            lines.append(
                f"| {label} | {name} | {100 * metrics['steady_state_error']:.3g} % | "
                f"{100 * metrics['rms_error']:.3g} % | "
                f"{'never' if np.isnan(settling) else f'{settling:.3g} s'} |"
            )
    return "\n".join(lines)


def save_comparison_figure(
    logs: dict[str, Log], scenario: Scenario, path: str | Path, labels: tuple[str, ...] = ()
) -> Path:
    """Normal force: true, adaptive estimate and observer, one panel per condition."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    chosen = labels or tuple(logs)
    figure, axes = plt.subplots(1, len(chosen), figsize=(4.2 * len(chosen), 3.4), sharey=True)
    axes = np.atleast_1d(axes)
    normal = scenario.task.contact.normal
    for axis, label in zip(axes, chosen, strict=True):
        log = logs[label]
        axis.plot(
            log.t,
            normal_component(log.h_observer, normal),
            "C3",
            lw=0.8,
            alpha=0.7,
            label="momentum observer",
        )
        axis.plot(log.t, normal_component(log.h, normal), "k", lw=1.2, label="true")
        axis.plot(log.t, normal_component(log.h_hat, normal), "C0", lw=1.2, label="adaptive ĥ")
        axis.axhline(scenario.task.desired_force, color="0.6", lw=0.8, ls=":")
        axis.set_title(label)
        axis.set_xlabel("t [s]")
        axis.grid(alpha=0.3)
    axes[0].set_ylabel("normal force [N]")
    axes[0].legend(loc="lower right", fontsize=8)
    figure.tight_layout()
    path = output_file("path", path)
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def summary(results: dict[str, dict[str, dict[str, float]]]) -> dict[str, Any]:
    """The results with plain floats (JSON-able)."""
    return {
        label: {name: {k: float(v) for k, v in m.items()} for name, m in by.items()}
        for label, by in results.items()
    }
