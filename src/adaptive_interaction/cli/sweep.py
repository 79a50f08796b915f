"""``adaptive-interaction sweep``: a robustness campaign and its table."""

from __future__ import annotations

import sys
from pathlib import Path

from tqdm import tqdm

from .. import scenarios
from ..errors import InvalidArgument
from ..simulation import Scenario
from .run import make_output_folder


def check_sweep_numbers(
    runs: int, seed: int, workers: int | None, drive_error: float | None
) -> None:
    """The campaign's numbers, each refused by its flag (before a ``--robot`` task is
    sized, which takes seconds)."""
    if runs < 1:
        raise InvalidArgument("--runs", "an integer >= 1", runs)
    if seed < 0:
        raise InvalidArgument("--seed", "an integer >= 0", seed)
    if workers is not None and workers < 1:
        raise InvalidArgument("--workers", "an integer >= 1", workers)
    if drive_error is not None and not 0.0 <= drive_error < 0.5:
        raise InvalidArgument("--drive-error", "a fraction in [0, 0.5)", drive_error)


def run_sweep(
    scenario: str | Scenario,
    runs: int,
    seed: int,
    safeguards: bool,
    workers: int | None,
    out: Path,
    show_progress: bool,
    stress: bool = False,
    plant: str = "pinocchio",
    drive_error: float | None = None,
) -> int:
    from ..analysis.sweep import sweep

    check_sweep_numbers(runs, seed, workers, drive_error)
    name = scenarios.get(scenario).name if isinstance(scenario, str) else scenario.name
    make_output_folder(out)
    bar = tqdm(
        total=runs,
        desc=f"sweep {name}",
        unit="run",
        disable=not (show_progress and sys.stderr.isatty()),
        file=sys.stderr,
    )

    def update(done: int, total: int) -> None:
        bar.n = done
        bar.refresh()

    try:
        result = sweep(
            scenario,
            runs,
            seed,
            safeguards=safeguards,
            max_workers=workers,
            progress=update,
            stress=stress,
            plant=plant,
            drive_error=drive_error,
        )
    finally:
        bar.close()
    label = ("safeguards" if safeguards else "no-safeguards") + ("-stress" if stress else "")
    label += "" if plant == "pinocchio" else f"-{plant}"
    label += "" if drive_error is None else f"-drive-error-{drive_error:g}"
    path = result.save(out / f"sweep-{name}-{label}.json")
    table = result.table()
    (out / f"sweep-{name}-{label}.md").write_text(table + "\n")
    print(table)
    print(f"wrote {path}")
    return 0
