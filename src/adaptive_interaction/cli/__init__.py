"""Command line: ``adaptive-interaction run|scenarios|bench|sweep``.

User errors (unknown scenario, unwritable output folder, ...) print one line on stderr and
exit with status 2; no traceback.

One module per subcommand (``run``, ``sweep``, ``bench``), the parser and the entry point.
"""

from __future__ import annotations

from .arm import user_robot_scenario
from .main import main
from .run import run

__all__ = ["main", "run", "user_robot_scenario"]
