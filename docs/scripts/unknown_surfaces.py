"""The unknown-surface scenarios on both plants: numbers and figures.

Runs ``paper-unknown-slope``, ``panda-unknown-table`` and ``panda-sphere`` on the built-in
plant and on MuJoCo, writes ``docs/figures/unknown-surfaces/<name>.png`` (the normal's
angle error on the built-in plant) and ``docs/figures/unknown-surfaces/metrics.json`` (the
surface metrics of both plants), and prints a Markdown table. Needs the ``[mujoco]`` extra.

    python docs/scripts/unknown_surfaces.py [OUT_DIR]
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import adaptive_interaction as ai
from adaptive_interaction.analysis.plots import normal_angle_figure
from adaptive_interaction.analysis.surface_metrics import normal_angle_error, surface_metrics

DOCS = Path(__file__).resolve().parents[1]
SCENARIOS = ("paper-unknown-slope", "panda-unknown-table", "panda-sphere")
PLANTS = ("pinocchio", "mujoco")


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    results: dict[str, dict[str, dict[str, float]]] = {}
    print("| scenario | plant | force error | angle error | tangential path error | slide |")
    print("|---|---|---|---|---|---|")
    for name in SCENARIOS:
        results[name] = {}
        for plant in PLANTS:
            scenario = ai.scenarios.get(name).replace(plant=plant)
            log = ai.simulate(scenario)
            metrics = surface_metrics(log, scenario)
            path, t = scenario.task.path, log.t - scenario.free_duration
            sliding = (t >= path.delay) & (t <= path.delay + path.duration)
            normals = [scenario.task.contact.normal_at(x) for x in log.x]
            force = (log.h[:, :3] * normals).sum(axis=1)
            angle = normal_angle_error(scenario.task.contact, log.x, log.n_hat)
            metrics["slide_surface_force_error"] = float(
                abs(force[sliding] - scenario.task.desired_force).max()
                / scenario.task.desired_force
            )
            metrics["slide_normal_angle_error_deg"] = math.degrees(float(angle[sliding].max()))
            results[name][plant] = metrics
            print(
                f"| `{name}` | {plant} | {100 * metrics['final_surface_force_error']:.3f} % "
                f"| {math.degrees(metrics['final_normal_angle_error']):.4f}° "
                f"| {1e3 * metrics['final_tangential_path_error']:.4f} mm "
                f"| {100 * metrics['slide_surface_force_error']:.1f} %, "
                f"{metrics['slide_normal_angle_error_deg']:.2f}° |"
            )
            if plant == "pinocchio":
                figure = normal_angle_figure(log, scenario)
                figure.savefig(out / f"{name}.png", dpi=110)
                plt.close(figure)
    (out / "metrics.json").write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else DOCS / "figures" / "unknown-surfaces")
