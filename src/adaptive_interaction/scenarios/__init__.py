"""Registered experiments: ``get(name)`` builds one, ``names()`` lists them.

``paper``, ``paper-adaptive`` and their comparisons (:mod:`.paper`): the paper's 2-DOF
arm. ``<arm>-table`` (:mod:`.table`): press and slide on a table, any spatial arm.
``<arm>-table-adaptive`` (:mod:`.table_identification`): an unknown payload identified in
15 s of free motion first (:mod:`.fast_identification`). ``paper-unknown-slope``,
``panda-unknown-table``, ``panda-sphere`` (:mod:`.unknown_surfaces`): surfaces the
controller is not told, the normal estimated online. Importing this package registers
them all, in that order. :func:`arm_task` (:mod:`.any_arm`) builds the contact task for
any arm a user brings (``run --robot``).
"""

# Registration order: the paper's scenarios, then the table tasks, the unknown surfaces.
from . import paper, table, table_identification, unknown_surfaces  # noqa: F401 (they register)

# isort: split
from .any_arm import arm_task
from .fast_identification import identification_first
from .paper import paper_identification_random, variants
from .reach import ArmReach, arm_reach
from .registry import ScenarioFactory, describe, get, names, register
from .table import inertia_scaled_gains, table_scenario
from .table_identification import table_identification_scenario
from .unknown_surfaces import normal_estimation

__all__ = [
    "ArmReach",
    "ScenarioFactory",
    "arm_reach",
    "arm_task",
    "describe",
    "get",
    "identification_first",
    "inertia_scaled_gains",
    "names",
    "normal_estimation",
    "paper_identification_random",
    "register",
    "table_identification_scenario",
    "table_scenario",
    "variants",
]
