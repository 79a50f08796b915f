"""The registered contact tasks on the built-in plant and on MuJoCo, side by side.

For each arm, runs its scenario on both plants, writes ``docs/figures/mujoco/<name>.png``
(MuJoCo's normal force, the estimate with its stiction band, the set point) and
``docs/figures/mujoco/plants.json`` (the hold metrics of both plants), and prints a
Markdown table. Needs the ``[mujoco]`` extra.

    python docs/scripts/plants_side_by_side.py [OUT_DIR]
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import adaptive_interaction as ai
from adaptive_interaction.analysis.metrics import contact_metrics
from adaptive_interaction.analysis.plots import normal_force_figure

DOCS = Path(__file__).resolve().parents[1]
SCENARIOS = ("paper", "panda-table", "ur5-table", "kinova-table", "xarm7-table")
KEYS = (
    "final_estimation_error",
    "final_force_error",
    "final_joint_error",
    "final_stiction_bound",
)


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    results: dict[str, dict[str, dict[str, float]]] = {}
    for name in SCENARIOS:
        results[name] = {}
        for plant in ("pinocchio", "mujoco"):
            scenario = ai.scenarios.get(name).replace(plant=plant)
            start = time.perf_counter()
            log = ai.simulate(scenario)
            seconds = time.perf_counter() - start
            metrics = {key: contact_metrics(log, scenario)[key] for key in KEYS}
            results[name][plant] = {**metrics, "run_seconds": seconds}
            if plant == "mujoco":
                figure = normal_force_figure(log, scenario)
                figure.axes[0].set_title(f"{name} on MuJoCo: normal contact force")
                figure.savefig(out / f"{name}.png", dpi=110)
                plt.close(figure)
    (out / "plants.json").write_text(json.dumps(results, indent=1))
    print("| scenario | plant | estimate error | force error | joint error [rad] | h_bound [N] |")
    print("| --- | --- | --- | --- | --- | --- |")
    for name, plants in results.items():
        for plant, m in plants.items():
            print(
                f"| {name} | {plant} | {100 * m['final_estimation_error']:.2g} % "
                f"| {100 * m['final_force_error']:.2g} % | {m['final_joint_error']:.1e} "
                f"| {m['final_stiction_bound']:.2f} |"
            )


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else DOCS / "figures" / "mujoco")
