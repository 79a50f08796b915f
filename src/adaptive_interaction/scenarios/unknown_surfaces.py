"""Unknown and curved surfaces: the contact normal estimated online (issue #15).

``paper-unknown-slope``
    The paper's task on its 2-DOF arm, the surface tilted by ``SLOPE_TILT`` (15°) about
    ``y`` (the arm moves in the x–z plane), rising along the path; the controller starts
    from a vertical ``n̂``.
``panda-unknown-table``
    The Panda's table task, the table tilted by ``TABLE_TILT`` (10°) about a horizontal
    axis ``TABLE_TILT_AZIMUTH`` (30°) from ``x`` (neither known to the controller).
``panda-sphere``
    The Panda tracing an arc over a sphere of radius ``SPHERE_RADIUS`` (0.3 m) at 5 N: the
    nominal path is the table's straight 15 cm stroke, ``TABLE_GAP`` above the sphere's top
    at its middle (12 mm above the sphere at its ends); its nearest-point projection on the
    sphere is a 28° arc, slid in ``SPHERE_STROKE_DURATION`` (6 s).

In each the controller is told only a vertical prior; the force loop (19) acts along the
estimate ``n̂`` and the path's motion is projected on the estimated tangent plane
(:class:`~adaptive_interaction.control.NormalEstimator`,
:class:`~adaptive_interaction.reference.TangentPlanePath`). Choices, and why:

* ``n̂``'s time constant, slower than the arm's inner loop and than ``ĥ``: ``n̂`` turns
  the reference, the arm's tracking error shows in ``ĥ`` as a tangential force, which
  feeds back into ``n̂``. ``PAPER_NORMAL_TIME_CONSTANT`` = 0.3 s on the paper's arm
  (``K_D``, ``Λ`` = 10; 0.1 s made that loop oscillate, 0.2 s left 0.8° after the
  slide), ``TABLE_NORMAL_TIME_CONSTANT`` = 0.1 s on the Panda (its inner loop, ``K_D =
  20 B_jj``, is twice as fast). On the sphere ``n̂`` lags the turning normal by
  ``τ v / R``: 0.9° at the stroke's peak speed (47 mm/s); with the table's 3 s stroke
  (94 mm/s) and τ = 0.1 s the tip left the sphere, so the sphere's stroke takes 6 s;
* the gate ``NORMAL_GATE`` = 0.75 ``h_d``: the start of the paper's task reads up to
  0.4 N (half its set point) in free space, a transient of the reference;
* the path waits ``SETTLE_DELAY`` = 3 s on the first contact (the paper's 1.5 s: the slope
  meets the sliding with ``n̂`` still 5° off) so that ``n̂`` converges at rest, then slides
  as in the paper, and holds ``HOLD`` = 2 s.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ..control import NormalEstimation
from ..reference import LinearPath
from ..robot import load_robot
from ..simulation import Scenario
from ..simulation.curved_surfaces import ContactSphere
from ..simulation.surfaces import ContactPlane
from .paper import paper
from .registry import description, register
from .table import TABLE_FORCE, TABLE_GAP, table_scenario

#: Tilt of the paper arm's surface about ``y`` [rad] (rising along the path).
SLOPE_TILT = math.radians(15.0)
#: Tilt of the Panda's table [rad], about a horizontal axis at this azimuth from ``x`` [rad].
TABLE_TILT = math.radians(10.0)
TABLE_TILT_AZIMUTH = math.radians(30.0)
#: Radius of ``panda-sphere``'s sphere [m].
SPHERE_RADIUS = 0.3
#: The normal estimate's time constants [s] (paper arm, Panda) and gate (a fraction of
#: ``h_d``).
PAPER_NORMAL_TIME_CONSTANT = 0.3
TABLE_NORMAL_TIME_CONSTANT = 0.1
NORMAL_GATE = 0.75
#: Duration of ``panda-sphere``'s stroke [s], and its shift bound [m] (the path's ends are
#: 12 mm above the sphere).
SPHERE_STROKE_DURATION = 6.0
SPHERE_MAX_SHIFT = 0.03
#: Path timing of these tasks [s]: the wait on the first contact, the hold at the end.
SETTLE_DELAY = 3.0
HOLD = 2.0
#: The controller's prior: the vertical, into a surface below the tool.
VERTICAL = (0.0, 0.0, -1.0)


def normal_estimation(desired_force: float, time_constant: float) -> NormalEstimation:
    """The estimate of these scenarios: a vertical prior, ``τ`` [s], the gate above."""
    return NormalEstimation(
        prior=np.array(VERTICAL),
        time_constant=time_constant,
        min_force=NORMAL_GATE * desired_force,
    )


def tilted(normal: tuple[float, float, float], axis: np.ndarray, angle: float) -> np.ndarray:
    """``normal`` turned by ``angle`` [rad] about the unit ``axis``."""
    return np.asarray(pin.AngleAxis(angle, axis).matrix() @ np.asarray(normal), dtype=float)


def _settled(path: LinearPath, duration: float | None = None) -> tuple[LinearPath, float]:
    """The path waiting ``SETTLE_DELAY`` first (its stroke in ``duration`` [s], default
    its own); the task's duration with the hold."""
    stroke = path.duration if duration is None else duration
    waiting = LinearPath(path.start, path.end, duration=stroke, delay=SETTLE_DELAY)
    return waiting, SETTLE_DELAY + stroke + HOLD


@register(
    "paper-unknown-slope",
    "Paper arm on a 15° slope it is not told: n̂ estimated from ĥ, force loop along it",
)
def paper_unknown_slope() -> Scenario:
    """The paper's task on a plane tilted by :data:`SLOPE_TILT` about ``y``, through the
    paper's surface point below the path start; vertical prior."""
    base = paper()
    normal = tilted(VERTICAL, np.array([0.0, -1.0, 0.0]), SLOPE_TILT)  # rises along +x
    start = base.task.path.start
    surface = ContactPlane(
        normal, (start[0], 0.0, base.task.contact.point[2]), base.task.contact.stiffness
    )
    path, duration = _settled(base.task.path)
    return base.replace(
        name="paper-unknown-slope",
        description=description("paper-unknown-slope"),
        contact=surface,
        path=path,
        task_duration=duration,
        normal_estimation=normal_estimation(base.task.desired_force, PAPER_NORMAL_TIME_CONSTANT),
    )


@register(
    "panda-unknown-table",
    "Panda table tilted 10° about an axis it is not told: n̂ from ĥ, press 5 N and slide",
)
def panda_unknown_table() -> Scenario:
    """The Panda's table task on a table tilted by :data:`TABLE_TILT` about the horizontal
    axis at :data:`TABLE_TILT_AZIMUTH`, through the table's point below the path start."""
    base = table_scenario(load_robot("panda"), name="panda-unknown-table")
    axis = np.array([math.cos(TABLE_TILT_AZIMUTH), math.sin(TABLE_TILT_AZIMUTH), 0.0])
    below_start = base.task.path.start - np.array([0.0, 0.0, TABLE_GAP])
    surface = ContactPlane(
        tilted(VERTICAL, axis, TABLE_TILT), below_start, base.task.contact.stiffness
    )
    path, duration = _settled(base.task.path)
    return base.replace(
        description=description("panda-unknown-table"),
        contact=surface,
        path=path,
        task_duration=duration,
        normal_estimation=normal_estimation(TABLE_FORCE, TABLE_NORMAL_TIME_CONSTANT),
    )


@register(
    "panda-sphere",
    "Panda tracing an arc over a 0.3 m sphere at 5 N, the normal estimated from ĥ",
)
def panda_sphere() -> Scenario:
    """The Panda's table stroke over a sphere of radius :data:`SPHERE_RADIUS` whose top is
    ``TABLE_GAP`` below the stroke's middle; the tip follows the stroke's projection."""
    base = table_scenario(load_robot("panda"), name="panda-sphere")
    middle = 0.5 * (base.task.path.start + base.task.path.end)
    center = middle - np.array([0.0, 0.0, SPHERE_RADIUS + TABLE_GAP])
    sphere = ContactSphere(center, SPHERE_RADIUS, base.task.contact.stiffness)
    path, duration = _settled(base.task.path, SPHERE_STROKE_DURATION)
    return base.replace(
        description=description("panda-sphere"),
        contact=sphere,
        path=path,
        task_duration=duration,
        max_shift=SPHERE_MAX_SHIFT,
        normal_estimation=normal_estimation(TABLE_FORCE, TABLE_NORMAL_TIME_CONSTANT),
    )
