"""``adaptive-interaction bench``: the source checkout's benchmark harness."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

from ..errors import AdaptiveInteractionError


def run_bench(arguments: Sequence[str]) -> int:
    """Run the source checkout's ``benchmarks/bench_step.py`` with ``arguments``.

    The benchmark harness is not part of the installed package (it would pull timing and
    baseline code into the library); it lives beside the tests in the repository.
    """
    script = _benchmark_script()
    if script is None:
        raise AdaptiveInteractionError(
            "bench: the benchmarks live in the source checkout (benchmarks/bench_step.py); "
            "run this command from the repository, or python benchmarks/bench_step.py"
        )
    print(f"bench: running {script}", file=sys.stderr)  # the checkout found, said
    return subprocess.call([sys.executable, str(script), *arguments])


def _benchmark_script() -> Path | None:
    """``benchmarks/bench_step.py`` in the working directory or above it, or beside an
    editable install."""
    candidates = [Path.cwd(), *Path.cwd().parents, Path(__file__).resolve().parents[3]]
    for folder in candidates:
        script = folder / "benchmarks" / "bench_step.py"
        if script.is_file():
            return script
    return None
