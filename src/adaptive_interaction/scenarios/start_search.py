"""The start of a task on any arm: the first candidate start from which the whole stroke
fits inside the joint limits, with its tracker and the lowest control rate that resolves
its contact (:func:`first_reachable`)."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator

import numpy as np

from .._validation import FloatArray
from ..errors import InvalidArgument, NoTaskFound, UnreachableTarget
from ..reference import ClosedLoopIK, InverseKinematics, LinearPath
from ..robot import Robot
from ..robot.model import limited_coordinates
from .contact_rate import CONTACT_RESOLUTION, contact_frequency
from .reach import ArmReach
from .task_sizing import holds_itself

#: Margin kept from the joint limits along the checked stroke [rad or m] (at most a tenth
#: of the joint's range).
LIMIT_MARGIN = 0.05
#: Control rates tried, lowest first [Hz] (:func:`first_reachable`): a stiffer surface
#: needs a faster loop.
CONTROL_RATES = (1000.0, 2000.0, 4000.0, 8000.0)

# A tracker factory and how it is described to the scenario: (make, scenario options).
# ``make(posture)`` builds the tracker as the run will (its null-space posture the start).
TrackerChoice = tuple[
    Callable[[FloatArray | None], ClosedLoopIK | InverseKinematics], dict[str, object]
]


def first_reachable(
    robot: Robot,
    reach: ArmReach,
    choices: Iterator[TrackerChoice],
    starts: list[FloatArray],
    half_strokes: list[FloatArray],
    press: Callable[[FloatArray], FloatArray],
    preferred: Callable[[FloatArray, float], bool],
    stiffness: float,
) -> tuple[dict[str, object], FloatArray, FloatArray, FloatArray, float]:
    """The first (tracker, start, stroke direction) from which the stroke
    ``start ± half_stroke`` fits (:func:`stroke_fits`), first among the starts where the
    drives hold the arm (:func:`~.task_sizing.holds_itself`) and ``preferred(q, rate)``, at
    the lowest control rate of :data:`CONTROL_RATES` [Hz] where one is, then the same
    without the holding, then the first that fits at all (at the highest rate); returns the
    tracker's options,
    the stroke's ends, the configuration at its beginning and the control rate.
    ``press(begin)`` is the tip's travel into the surface.

    The preference is tested at the start's own configuration, cheaply; only a preferred
    start gets the stroke check, which runs the tracker through 4.5 s of the task. (Checking
    every start cost 8 minutes on a 1e7 N/m surface, where no start is preferred at 1 kHz.)
    A start counts at a rate only where that rate resolves its contact on a surface of
    ``stiffness`` (:func:`~.contact_rate.resolves_contact`).

    Raises:
        NoTaskFound: No candidate fits.
        InvalidArgument: ``stiffness``: no start's contact is resolved at the highest rate.
    """
    trackers = [(make(None), make, options) for make, options in choices]
    keys = [
        (c, start - half, start + half)
        for c in range(len(trackers))
        for start in starts
        for half in half_strokes
    ]
    configurations: dict[int, FloatArray] = {}
    frequencies: dict[int, float] = {}  # each start's contact frequency [rad/s], once
    failed: set[int] = set()
    last_error: UnreachableTarget | None = None
    tried = 0
    softest = math.inf  # the lowest contact frequency among the starts [rad/s]
    passes = [(rate, hold) for hold in (True, False) for rate in CONTROL_RATES]
    for rate, hold in (*passes, (None, False)):  # None: the fallback, any start that fits
        top = CONTROL_RATES[-1] if rate is None else rate
        for index, (c, begin, end) in enumerate(keys):
            if index in failed:
                continue
            ik, make, options = trackers[c]
            guess = reach.nearest(begin)
            try:
                if index not in configurations:
                    configurations[index] = ik.solve(guess, begin)
                    normal = press(begin) / np.linalg.norm(press(begin))
                    frequencies[index] = contact_frequency(
                        robot, configurations[index], normal, stiffness
                    )
                q_begin, omega = configurations[index], frequencies[index]
                softest = min(softest, omega)
                if omega > CONTACT_RESOLUTION * top:
                    continue
                if rate is not None and not preferred(q_begin, rate):
                    continue
                if hold and not holds_itself(robot, q_begin):
                    continue
                tried += 1
                q = stroke_fits(robot, ik, make, guess, begin, end, press(begin))
            except UnreachableTarget as error:
                last_error = error
                failed.add(index)
                continue
            return options, begin, end, q, top
    if softest > CONTACT_RESOLUTION * CONTROL_RATES[-1]:
        top = CONTROL_RATES[-1]
        limit = stiffness * (CONTACT_RESOLUTION * top / softest) ** 2
        raise InvalidArgument(
            "stiffness",
            f"a surface a {top / 1000:g} kHz loop resolves on {robot.name} (contact frequency"
            f" times period ≤ {CONTACT_RESOLUTION:g}: at most {limit:.3g} N/m at its best "
            "start)",
            f"{stiffness:g} N/m",
        )
    assert last_error is not None  # every key failed
    raise NoTaskFound(robot.name, tried, last_error)


def stroke_fits(
    robot: Robot,
    ik: ClosedLoopIK | InverseKinematics,
    make: Callable[[FloatArray | None], ClosedLoopIK | InverseKinematics],
    guess: FloatArray,
    begin: FloatArray,
    end: FloatArray,
    press: FloatArray,
) -> FloatArray:
    """The configuration at ``begin`` if the stroke to ``end`` is reached at 7 points, both
    where it starts (above the surface) and ``press`` deeper (pressing), each at least
    ``LIMIT_MARGIN`` (a tenth of a short joint's range) inside the joint limits, and if the
    run's own tracker follows it (pressing, then sliding) inside the limits: a redundant
    arm's CLIK drifts in the null space away from the poses the points check.

    Raises:
        UnreachableTarget: A point is not reached or is too near a limit.
    """
    lower, upper = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    limited = limited_coordinates(robot.model)
    # A margin off the limits: the run's CLIK drifts in the null space from the checked poses.
    # At most a tenth of a joint's range (a 0.2 m slider keeps 0.16 m, not 0.1 m, of travel).
    margin = np.minimum(LIMIT_MARGIN, 0.1 * np.where(limited, upper - lower, np.inf))
    lower, upper = lower + margin, upper - margin
    q_begin = q = ik.solve(guess, begin)
    for depth in (np.zeros(3), press):
        for s in np.linspace(0.0, 1.0, 7):
            target = begin + s * (end - begin) + depth
            q = ik.solve(q, target)
            if np.any((q < lower)[limited] | (q > upper)[limited]):
                raise UnreachableTarget(0.0, target, 0.0, "too near a joint limit")
    tracker = make(q_begin)  # the run's tracker: its null-space posture is the start
    tracker.reset(q_begin)
    dt, t = 1e-3, 0.0
    pressing = LinearPath(begin, begin + press, 0.5)
    sliding = LinearPath(begin + press, end + press, 3.0, delay=1.0)  # the run's timing
    for segment in (pressing, sliding):
        for k in range(round((segment.delay + segment.duration) / dt) + 1):
            tracker.track(*segment.sample(k * dt), dt, t)  # raises past a limit, a singularity
            t += dt
    return q_begin
