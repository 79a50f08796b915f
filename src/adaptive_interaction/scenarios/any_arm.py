"""A contact task for any arm from 2 joints up (``run --robot``): press and slide, sized to
the arm.

:func:`arm_task` looks at what the tip can do (:func:`arm_reach`: how many directions its
joints move it in, the plane a planar arm moves in, how far it reaches) and builds the task
from that:

* 6 joints or more, spatial: :func:`~.table.table_scenario` (tool down, full orientation),
  or, where its fixed sizes do not fit the arm, the same sized to the reach;
* 5 joints, spatial: the tool axis held down, its spin left free (``held_orientation="axis"``);
  4 joints: the position only, the spare joint holding the posture; 3 joints: exact
  position IK;
* planar (2 or more joints moving the tip in a world coordinate plane): exact IK on the
  plane's two axes (CLIK on them with 3 joints or more, the others holding the posture in
  its null space), a horizontal surface when gravity lies in the plane (the paper's arm),
  a wall when the plane is horizontal; the two in-plane forces estimated.

The surface, the start and the stroke scale with the reach ``R`` (the farthest tip distance
from the first joint over random configurations inside the limits): starts at 0.35–0.7 R
from the base, a stroke of ``min(TABLE_STROKE, 0.3 R)``, each start kept only if the whole
stroke is reachable inside the joint limits with what is held, and those where every drive
holds the arm with at most 60 % of its URDF effort limit tried first
(:func:`~.task_sizing.holds_itself`; the registered table's fixed start too). Gains:
:meth:`~adaptive_interaction.control.Gains.for_robot` at the start pose with the surface's
stiffness (every loop at the same rate on any arm, and the force built at 2 /s however
much stiffer the surface is than the arm).
"""

from __future__ import annotations

from collections.abc import Iterator
from functools import partial

import numpy as np

from .._validation import FloatArray, check_type, positive_scalar, two_or_more_dofs
from ..control import Phase
from ..errors import InvalidArgument, NoTaskFound, UnreachableTarget
from ..reference import TOOL_DOWN, ClosedLoopIK, InverseKinematics, LinearPath
from ..robot import Robot
from ..simulation import Scenario
from ..simulation.surfaces import ContactPlane
from .contact_rate import resolves_contact
from .reach import ArmReach, arm_reach
from .start_search import TrackerChoice, first_reachable, stroke_fits
from .table import (
    TABLE_FORCE,
    TABLE_FORCE_BANDWIDTH,
    TABLE_FORCE_RATE,
    TABLE_STIFFNESS,
    TABLE_STROKE,
    TOOL_DOWN_ORIENTATIONS,
    table_scenario,
)
from .task_sizing import (
    builds_fast,
    explain_a_deep_press,
    gap,
    holds_itself,
    max_shift,
    press_depth,
    task_gains,
    task_wrench,
)

#: Fractions of the reach tried as the start's distance from the base, nearest-first order.
REACH_FRACTIONS = (0.55, 0.5, 0.6, 0.45, 0.65, 0.4, 0.7, 0.35)
#: Start heights tried, relative to the base, as fractions of the reach.
HEIGHT_FRACTIONS = (-0.3, -0.15, 0.0, -0.45, 0.15, 0.3, -0.6)
#: Contact task length after the stroke's start (wait 1.5 s, slide 3 s, hold 3 s) [s].
TASK_DURATION = 7.5


def arm_task(
    robot: Robot,
    name: str | None = None,
    desired_force: float = TABLE_FORCE,
    stiffness: float = TABLE_STIFFNESS,
    duration: float | None = None,
) -> Scenario:
    """The press-and-slide task for ``robot`` (module docstring).

    Args:
        robot: Any fixed-base arm with its tip frame (2 joints or more).
        name: Scenario name; default ``<robot>-task``.
        desired_force: ``h_d`` [N], > 0.
        stiffness: Surface stiffness [N/m], > 0.
        duration: Contact task length [s]; default :data:`TASK_DURATION`. The slide takes
            3 s after a 1.5 s wait, so shorter tasks end during or before it.

    Raises:
        InvalidArgument: The tip moves in fewer than 2 directions (a tip frame on a joint
            axis: give a tool point with ``tip_offset``), a tilted planar arm, or a surface
            too stiff for the fastest control rate to resolve
            (:mod:`~.contact_rate`).
        UnreachableTarget: No start from which the stroke is reachable.
    """
    check_type("robot", robot, Robot)
    positive_scalar("desired_force", desired_force)
    positive_scalar("stiffness", stiffness)
    task_duration = TASK_DURATION if duration is None else positive_scalar("duration", duration)
    name = name or f"{robot.name}-task"
    _two_or_more_unlocked(robot)  # before the tip check: one joint moves it 1 way
    reach = arm_reach(robot)
    if reach.position_rank < 2:
        raise InvalidArgument(
            "tip_frame",
            "a tip its joints move in at least 2 directions (a frame on a joint axis does "
            "not move: give a tool point, tip_offset / --tip-offset X Y Z)",
            f"{robot.tip_frame!r} of {robot.name}, moved in {reach.position_rank} direction",
        )
    if reach.position_rank == 3 and robot.nv >= 6:
        try:  # the registered arms' task, where its fixed sizes fit the arm
            scenario = table_scenario(robot, name, desired_force, stiffness)
            assert scenario.task.initial_guess is not None
            orientation = scenario.task.tool_orientation
            stroke_fits(
                robot,
                ClosedLoopIK(robot, orientation),
                lambda posture: ClosedLoopIK(robot, orientation, posture=posture),
                scenario.task.initial_guess,
                scenario.task.path.start,
                scenario.task.path.end,
                press_depth(desired_force, stiffness) * scenario.task.contact.normal,
            )
            # At 1 kHz only: where that is too slow, the search below finds a start that
            # is fast enough at 1 kHz, or the lowest rate that is.
            q_start, normal = scenario.task.initial_guess, scenario.task.contact.normal
            wrench = task_wrench(robot, 2)
            fast = builds_fast(robot, q_start, wrench, stiffness, wrench.index("fz"))
            holds = holds_itself(robot, q_start)
            if fast and holds and resolves_contact(robot, q_start, normal, stiffness, 1000.0):
                n, start = scenario.task.contact.normal, scenario.task.path.start
                surface = ContactPlane(n, start + gap(desired_force, stiffness) * n, stiffness)
                # The table tasks' K_h (1e-3) suits their 5000 N/m; another surface gets
                # the rule's (a 1e5 N/m surface with 1e-3 built the force at 0.1 /s).
                gains = (
                    scenario.gains
                    if stiffness == TABLE_STIFFNESS
                    else task_gains(robot, scenario.task.initial_guess, 1000.0, None, stiffness)
                )
                return scenario.replace(
                    task_duration=task_duration,
                    contact=surface,
                    max_shift=max_shift(desired_force, stiffness),
                    gains=gains,
                )
        except UnreachableTarget:
            pass
    task = _spatial_task if reach.position_rank == 3 else _planar_task
    try:
        return task(robot, reach, name, desired_force, stiffness, task_duration)
    except NoTaskFound as error:
        explain_a_deep_press(reach, desired_force, stiffness, error)
        raise


def _two_or_more_unlocked(robot: Robot) -> None:
    """Refuse fewer than 2 joints, naming the locked ones where there are (the joints off
    the tip frame's chain, locked by ``run --robot``)."""
    if robot.nv < 2 and robot.locked_joints:
        raise InvalidArgument(
            "robot",
            "an arm with at least 2 degrees of freedom",
            f"{robot.name} with nv = {robot.nv}: the joints {sorted(robot.locked_joints)} are "
            f"locked (off the chain of the tip frame {robot.tip_frame!r}, or as asked)",
        )
    two_or_more_dofs(robot.name, robot.nv)


def _down_orientations() -> list[FloatArray]:
    """Tool orientations with one tool axis pointing straight down: the table tasks' two
    (:data:`~.table.TOOL_DOWN_ORIENTATIONS`), then each other axis, either way (a TALOS
    gripper points along its y)."""
    orientations = list(TOOL_DOWN_ORIENTATIONS)
    for k in (2, 0, 1):
        for sign in (1.0, -1.0):
            columns = np.zeros((3, 3))
            columns[:, k] = (0.0, 0.0, -sign)
            columns[:, (k + 1) % 3] = (1.0, 0.0, 0.0)
            columns[:, (k + 2) % 3] = np.cross(columns[:, k], columns[:, (k + 1) % 3])
            if not any(np.allclose(columns, known) for known in orientations):
                orientations.append(columns)
    return orientations


def _closed_loop_ik(
    robot: Robot, orientation: FloatArray, held: str, tool_axis: int, posture: FloatArray | None
) -> ClosedLoopIK:
    return ClosedLoopIK(robot, orientation, posture=posture, held=held, tool_axis=tool_axis)


def _spatial_choices(robot: Robot) -> Iterator[TrackerChoice]:
    """Trackers for a spatial arm: the orientation held as far as its DOF allow, tool-down
    orientations in order."""
    if robot.nv == 3:
        yield (lambda _: InverseKinematics(robot, (0, 1, 2))), {"ik_axes": (0, 1, 2)}
        return
    # Six joints or more: the full orientation, else (an arm whose limits forbid it, the
    # TALOS arm) the tool axis only, the spare joint in the null space.
    holds = ("full", "axis") if robot.nv >= 6 else ("axis",) if robot.nv == 5 else ("none",)
    for held in holds:
        for orientation in _down_orientations() if held != "none" else [TOOL_DOWN]:
            tool_axis = int(np.argmin(orientation[2]))  # the tool axis pointing down (−z)
            options: dict[str, object] = {
                "tool_orientation": orientation,
                "held_orientation": held,
                "tool_axis": tool_axis,
            }
            yield partial(_closed_loop_ik, robot, orientation, held, tool_axis), options


def _spatial_task(
    robot: Robot, reach: ArmReach, name: str, force: float, stiffness: float, duration: float
) -> Scenario:
    wrench = task_wrench(robot, 2)
    radial = _radial_direction(robot, reach)
    side = np.cross([0.0, 0.0, 1.0], radial)
    stroke = min(TABLE_STROKE, 0.3 * reach.reach)
    starts = [
        reach.base + reach.reach * (r * radial + np.array([0.0, 0.0, h]))
        for r in REACH_FRACTIONS
        for h in HEIGHT_FRACTIONS
    ]
    depth = press_depth(force, stiffness)
    found = first_reachable(
        robot,
        reach,
        _spatial_choices(robot),
        starts,
        [0.5 * stroke * side, 0.5 * stroke * radial],  # across the reach, else along it
        lambda begin: np.array([0.0, 0.0, -depth]),
        lambda q, rate: builds_fast(robot, q, wrench, stiffness, wrench.index("fz"), rate),
        stiffness,
    )
    sizes = (force, stiffness, duration)
    return _scenario(robot, name, sizes, np.array([0.0, 0.0, -1.0]), wrench, found)


def _planar_task(
    robot: Robot, reach: ArmReach, name: str, force: float, stiffness: float, duration: float
) -> Scenario:
    assert reach.plane_axis is not None
    axes = tuple(a for a in (0, 1, 2) if a != reach.plane_axis)
    # Gravity in the plane: a horizontal surface pressed downwards, the slide horizontal.
    # A horizontal plane: a wall across the first in-plane axis, the slide along the other.
    press, slide = (2, axes[0]) if 2 in axes else (axes[0], axes[1])
    wrench = task_wrench(robot, press)
    pressed = wrench.index(("fx", "fy", "fz")[press])
    stroke = min(TABLE_STROKE, 0.3 * reach.reach)
    half_stroke = np.zeros(3)
    half_stroke[slide] = 0.5 * stroke
    starts = []
    for r in REACH_FRACTIONS:
        for h in HEIGHT_FRACTIONS:
            for sign in (1.0, -1.0):
                point = reach.base.copy()
                if press == 2:
                    point[slide] += sign * r * reach.reach
                    point[2] += h * reach.reach
                else:
                    point[press] += sign * r * reach.reach
                    point[slide] += h * reach.reach
                starts.append(point)
    choice: TrackerChoice = ((lambda _: InverseKinematics(robot, axes)), {"ik_axes": axes})
    if robot.nv > 2:  # redundant in its plane: the in-plane position by CLIK, a posture
        planar = partial(ClosedLoopIK, robot, TOOL_DOWN, held="none", position_axes=axes)
        choice = (
            (lambda posture: planar(posture=posture)),
            {
                "tool_orientation": TOOL_DOWN,
                "held_orientation": "none",
                "ik_axes": axes,
            },
        )
    choices = iter([choice])

    def normal_at(begin: FloatArray) -> FloatArray:
        normal = np.zeros(3)
        normal[press] = -1.0 if press == 2 else float(np.sign(begin[press] - reach.base[press]))
        return normal

    depth = press_depth(force, stiffness)
    found = first_reachable(
        robot,
        reach,
        choices,
        starts,
        [half_stroke],
        lambda begin: depth * normal_at(begin),
        lambda q, rate: builds_fast(robot, q, wrench, stiffness, pressed, rate),
        stiffness,
    )
    sizes = (force, stiffness, duration)
    return _scenario(robot, name, sizes, normal_at(found[1]), wrench, found)


def _radial_direction(robot: Robot, reach: ArmReach) -> FloatArray:
    """The horizontal direction from the base to the tip at the reference posture (x if
    the tip is above the base)."""
    tip = ClosedLoopIK(robot).tip_position(robot.reference_posture) - reach.base
    horizontal = np.array([tip[0], tip[1], 0.0])
    norm = float(np.linalg.norm(horizontal))
    return horizontal / norm if norm > 0.1 * reach.reach else np.array([1.0, 0.0, 0.0])


def _scenario(
    robot: Robot,
    name: str,
    sizes: tuple[float, float, float],
    normal: FloatArray,
    wrench: tuple[str, ...],
    found: tuple[dict[str, object], FloatArray, FloatArray, FloatArray, float],
) -> Scenario:
    """The task from the search's result ``found`` (:func:`~.start_search.first_reachable`):
    ``sizes`` are the set point [N], the stiffness [N/m] and the task length [s]."""
    force, stiffness, duration = sizes
    options, begin, end, q_start, rate = found
    surface = ContactPlane(normal, begin + gap(force, stiffness) * normal, stiffness)
    return Scenario.of(
        name=name,
        description=f"{robot.name}: press {force:g} N on a surface and slide",
        robot=robot,
        control_rate=rate,
        gains=task_gains(robot, q_start, rate, wrench, stiffness),
        wrench=wrench,
        contact=surface,
        desired_force=force,
        path=LinearPath(begin, end, duration=3.0, delay=1.5),
        task_duration=duration,
        force_gain=TABLE_FORCE_BANDWIDTH * TABLE_FORCE_RATE / stiffness,
        force_rate_gain=TABLE_FORCE_RATE / stiffness,
        max_shift=max_shift(force, stiffness),
        task_phase=Phase.CONTACT,
        initial_guess=q_start,
        integrator="implicit-euler",
        physics_substeps=4,
        **options,
    )
