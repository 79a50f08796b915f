"""Compare the adaptive wrench estimate with the generalized-momentum observer.

Runs the paper scenario under four conditions (exact model, unknown payload, sensor
noise, noise + delay) with the observer at two gains, and writes the Markdown tables,
a JSON file and the figure to ``docs/figures/`` (or the folder given as the first
argument).

    python docs/scripts/compare_estimators.py [OUT_DIR]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import adaptive_interaction as ai
from adaptive_interaction.analysis.comparison import (
    compare_estimators,
    comparison_table,
    save_comparison_figure,
    summary,
)

DOCS = Path(__file__).resolve().parents[1]  # docs/, whatever the working directory


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    scenario = ai.scenarios.get("paper")
    report = {}
    for gain in (50.0, 5.0):
        results, logs = compare_estimators(scenario, observer_gain=gain)
        report[f"K_O = {gain:g} 1/s"] = summary(results)
        print(f"### Momentum observer K_O = {gain:g} 1/s\n")
        print(comparison_table(results) + "\n")
        figure = save_comparison_figure(logs, scenario, out / f"estimators_K{gain:g}.png")
        print(f"wrote {figure}\n")
    (out / "estimators.json").write_text(json.dumps(report, indent=1) + "\n")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else DOCS / "figures")
