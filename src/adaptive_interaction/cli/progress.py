"""The command line's progress bars (tqdm, on stderr, only into a terminal)."""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any

from tqdm import tqdm


def progress_bar(label: str, enabled: bool) -> tuple[Any, Callable[[int, int], None]]:
    """A bar and its ``update(done, total)``; close the bar when done."""
    # No bar into a redirected stream: a log file would get one line per refresh.
    enabled = enabled and sys.stderr.isatty()
    bar = tqdm(total=0, desc=label, unit="step", disable=not enabled, leave=False, file=sys.stderr)

    def update(done: int, total: int) -> None:
        if bar.total != total:
            bar.total = total
        bar.n = done
        bar.refresh()

    return bar, update
