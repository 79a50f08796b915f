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
from . import paper, table, table_identification, unknown_surfaces

# isort: split
from . import any_arm, fast_identification, reach
from .any_arm import arm_task
from .fast_identification import identification_first
from .paper import (
    EXCITATION_WINDOW,
    PAPER_ADAPTATION_RATE,
    PAPER_EXCITATION,
    PAPER_FREE_POSTURE,
    PAPER_GAINS,
    paper_identification_random,
    variants,
)
from .reach import ArmReach, arm_reach
from .registry import ScenarioFactory, describe, get, names, register
from .table import (
    TABLE_DAMPING_RATE,
    TABLE_FORCE,
    TABLE_FORCE_BANDWIDTH,
    TABLE_FORCE_RATE,
    TABLE_GAP,
    TABLE_LAMBDA,
    TABLE_STIFFNESS,
    TABLE_STROKE,
    TABLE_WRENCH_GAIN,
    TOOL_DOWN_ORIENTATIONS,
    inertia_scaled_gains,
    table_scenario,
)
from .table_identification import (
    TABLE_ADAPTATION_RATE,
    TABLE_CLEARANCE,
    TABLE_EXCITATION,
    TABLE_PAYLOAD,
    TABLE_PAYLOAD_CENTER,
    TABLE_REGULARIZATION,
    TABLE_REGULARIZATION_PER_ARM,
    table_identification_scenario,
)
from .unknown_surfaces import (
    HOLD,
    NORMAL_GATE,
    PAPER_NORMAL_TIME_CONSTANT,
    SETTLE_DELAY,
    SLOPE_TILT,
    SPHERE_MAX_SHIFT,
    SPHERE_RADIUS,
    SPHERE_STROKE_DURATION,
    TABLE_NORMAL_TIME_CONSTANT,
    TABLE_TILT,
    TABLE_TILT_AZIMUTH,
    normal_estimation,
)

__all__ = [
    "EXCITATION_WINDOW",
    "HOLD",
    "NORMAL_GATE",
    "PAPER_ADAPTATION_RATE",
    "PAPER_EXCITATION",
    "PAPER_FREE_POSTURE",
    "PAPER_GAINS",
    "PAPER_NORMAL_TIME_CONSTANT",
    "SETTLE_DELAY",
    "SLOPE_TILT",
    "SPHERE_MAX_SHIFT",
    "SPHERE_RADIUS",
    "SPHERE_STROKE_DURATION",
    "TABLE_ADAPTATION_RATE",
    "TABLE_CLEARANCE",
    "TABLE_DAMPING_RATE",
    "TABLE_EXCITATION",
    "TABLE_FORCE",
    "TABLE_FORCE_BANDWIDTH",
    "TABLE_FORCE_RATE",
    "TABLE_GAP",
    "TABLE_LAMBDA",
    "TABLE_NORMAL_TIME_CONSTANT",
    "TABLE_PAYLOAD",
    "TABLE_PAYLOAD_CENTER",
    "TABLE_REGULARIZATION",
    "TABLE_REGULARIZATION_PER_ARM",
    "TABLE_STIFFNESS",
    "TABLE_STROKE",
    "TABLE_TILT",
    "TABLE_TILT_AZIMUTH",
    "TABLE_WRENCH_GAIN",
    "TOOL_DOWN_ORIENTATIONS",
    "ArmReach",
    "ScenarioFactory",
    "any_arm",
    "arm_reach",
    "arm_task",
    "describe",
    "fast_identification",
    "get",
    "identification_first",
    "inertia_scaled_gains",
    "names",
    "normal_estimation",
    "paper",
    "paper_identification_random",
    "reach",
    "register",
    "table",
    "table_identification",
    "table_identification_scenario",
    "table_scenario",
    "unknown_surfaces",
    "variants",
]
