"""Figures of the robustness work: loss and return of contact, and the sweep campaigns.

    python docs/scripts/robustness_figures.py [OUT_DIR] [SWEEP_DIR]

Writes ``contact_loss.png`` (the paper scenario with contact detection; the surface
retreats 3 mm for 0.5 s) and ``sweeps.png`` (final force error distributions from the
campaign JSON files written by ``adaptive-interaction sweep``).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import adaptive_interaction as ai
from adaptive_interaction.analysis.metrics import normal_component

DOCS = Path(__file__).resolve().parents[1]  # docs/, whatever the working directory


def contact_loss(out: Path) -> Path:
    base = ai.scenarios.get("paper")
    scenario = base.replace(
        task_duration=10.0,
        contact_detection=ai.control.ContactDetection.for_force(base.task.desired_force),
        faults=ai.simulation.Faults(
            surface_step=ai.simulation.SurfaceStep(start=4.0, duration=0.5, depth=0.003)
        ),
    )
    log = ai.simulate(scenario)
    normal = scenario.task.contact.normal
    tare = np.asarray(log.metadata["tare"], dtype=float)
    figure, axis = plt.subplots(figsize=(8, 3.4))
    axis.plot(log.t, normal_component(log.h, normal), "k", lw=1.2, label="true force")
    axis.plot(
        log.t, normal_component(log.h_hat - tare, normal), "C0", lw=1.2, label="estimate − tare"
    )
    axis.axhline(scenario.task.desired_force, color="0.6", ls=":", lw=0.8)
    axis.fill_between(
        log.t,
        0,
        1,
        where=log.in_contact,
        transform=axis.get_xaxis_transform(),
        color="C2",
        alpha=0.12,
        label="detected contact",
    )
    axis.axvspan(4.0, 4.5, color="C3", alpha=0.12, label="surface retracted 3 mm")
    axis.set_xlabel("t [s]")
    axis.set_ylabel("normal force [N]")
    axis.legend(fontsize=8, loc="upper left")
    axis.grid(alpha=0.3)
    figure.tight_layout()
    path = out / "contact_loss.png"
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def sweeps(out: Path, folder: Path) -> Path:
    figure, axes = plt.subplots(2, 2, figsize=(9, 5.6))
    for row, (suffix, top) in enumerate((("", 60.0), ("-stress", 500.0))):
        for axis, scenario in zip(axes[row], ("paper", "panda-table"), strict=True):
            for label, colour in (("safeguards", "C0"), ("no-safeguards", "C3")):
                path = folder / f"sweep-{scenario}-{label}{suffix}.json"
                if not path.exists():
                    continue
                runs = json.loads(path.read_text())["runs"]
                errors = [100 * r["final_force_error"] for r in runs if not r["diverged"]]
                errors = np.clip(errors, 0, top)  # the last bin holds everything beyond
                diverged = sum(r["diverged"] for r in runs)
                axis.hist(
                    errors,
                    bins=30,
                    range=(0, top),
                    alpha=0.5,
                    color=colour,
                    label=f"{label} ({diverged} diverged)",
                )
            ranges = "stress ranges" if suffix else "nominal ranges"
            axis.set_title(f"{scenario}, {ranges}", fontsize=10)
            axis.set_xlabel("final force error [% of h_d]")
            axis.legend(fontsize=8)
        axes[row][0].set_ylabel("runs")
    figure.tight_layout()
    path = out / "sweeps.png"
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else DOCS / "figures"
    folder = Path(sys.argv[2]) if len(sys.argv) > 2 else DOCS / "sweeps"
    out.mkdir(parents=True, exist_ok=True)
    print(contact_loss(out))
    print(sweeps(out, folder))
