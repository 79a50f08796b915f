"""Euclidean law (8) against log-Cholesky (physically consistent) adaptation.

For each two-phase scenario, on a random exciting motion
(``excitation_design.random_motion_scenario``: 120 s on the paper arm, 60 s on the large
arms, no least-squares fit), runs both laws and reports how many logged estimates are not
a physical set of rigid bodies (a pseudo-inertia not positive definite, or a negative
friction / rotor inertia), the smallest pseudo-inertia eigenvalue reached, the torque
prediction gain of the identification and the final force errors. Writes
``consistent_adaptation.json`` and prints a Markdown table.

    python docs/scripts/consistent_adaptation.py [OUT_DIR] [SCENARIO ...]
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

import adaptive_interaction as ai
from adaptive_interaction.analysis.identification_metrics import identification_metrics
from adaptive_interaction.analysis.metrics import contact_metrics
from adaptive_interaction.dynamics.physical import nonnegative_indices, physical_margin
from adaptive_interaction.scenarios.excitation_design import random_motion_scenario

SCENARIOS = ("paper-adaptive", "xarm7-table-adaptive", "kinova-table-adaptive")

DOCS = Path(__file__).resolve().parents[1]  # docs/, whatever the working directory


def evaluate(name: str, parametrization: str) -> dict[str, float]:
    scenario = random_motion_scenario(name).replace(parametrization=parametrization)
    start = time.perf_counter()
    log = ai.simulate(scenario)
    elapsed = time.perf_counter() - start
    regressor = ai.Regressor(scenario.robot)
    joint = nonnegative_indices(regressor)
    rows = log.theta_hat[::10]
    margins = np.array([np.min(physical_margin(regressor, theta)) for theta in rows])
    invalid = (margins <= 0) | np.any(rows[:, joint] < 0, axis=1)
    contact = contact_metrics(log, scenario)
    identification = identification_metrics(log, scenario)
    return {
        "invalid_fraction": float(np.mean(invalid)),
        "smallest_margin": float(np.min(margins)),
        "torque_error_reduction": identification["torque_error_reduction"],
        "final_force_error": contact["final_force_error"],
        "final_estimate_error": contact["final_estimate_error"],
        "final_joint_error": contact["final_joint_error"],
        "seconds": elapsed,
    }


def main(out: Path, names: tuple[str, ...]) -> None:
    out.mkdir(parents=True, exist_ok=True)
    report = {
        name: {law: evaluate(name, law) for law in ai.control.PARAMETRIZATIONS} for name in names
    }
    (out / "consistent_adaptation.json").write_text(json.dumps(report, indent=1) + "\n")
    print(
        "| scenario | law | non-physical steps | smallest pseudo-inertia eigenvalue | "
        "torque error reduction | final force error | final estimate error |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for name, by_law in report.items():
        for law, m in by_law.items():
            print(
                f"| {name} | {law} | {100 * m['invalid_fraction']:.3g} % | "
                f"{m['smallest_margin']:.3g} | {m['torque_error_reduction']:.3g}× | "
                f"{100 * m['final_force_error']:.3g} % | {100 * m['final_estimate_error']:.3g} % |"
            )


if __name__ == "__main__":
    arguments = sys.argv[1:]
    folder = Path(arguments[0]) if arguments else DOCS
    main(folder, tuple(arguments[1:]) or SCENARIOS)
