"""The sizes of the press-and-slide task (:func:`~.any_arm.arm_task`) from the set point
``h_d`` [N] and the surface's stiffness ``k`` [N/m]: the estimated wrench, the start's gap,
the shift bound, the press depth, whether the gains build the force fast enough, and
whether the drives hold the arm at the start."""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin

from .._validation import FloatArray
from ..control import Gains
from ..control.gains import FORCE_BUILD_RATE, SLOPE
from ..errors import InvalidArgument, NoTaskFound, UnresolvedContact
from ..robot import Robot
from .reach import ArmReach
from .table import TABLE_GAP

__all__ = [
    "builds_fast",
    "explain_a_deep_press",
    "gap",
    "holds_itself",
    "max_shift",
    "press_depth",
    "task_gains",
    "task_wrench",
]

#: Largest share of a joint's URDF effort limit that holding the arm at the task's start
#: may take: the identification motion may use 80 % of it
#: (:attr:`~adaptive_interaction.reference.ExcitationLimits.torque_fraction`), so a quarter
#: of that stays free to move the arm about the pose.
HOLDING_FRACTION = 0.6


def task_wrench(robot: Robot, press: int) -> tuple[str, ...]:
    """The robot's wrench components (:attr:`Robot.wrench`: the forces its tip moves along,
    unless the user chose others); they must include the force along the pressed world axis
    ``press`` (0, 1, 2), which the force loop (19) regulates."""
    pressed = ("fx", "fy", "fz")[press]
    if pressed not in robot.wrench:
        raise InvalidArgument(
            "wrench",
            f"components including {pressed!r}: the task presses along {'xyz'[press]}",
            robot.wrench,
        )
    return robot.wrench


def task_gains(
    robot: Robot,
    q: FloatArray,
    control_rate: float,
    wrench: tuple[str, ...] | None,
    stiffness: float,
) -> Gains:
    """:meth:`Gains.for_robot` for the task's surface. Its :class:`UnresolvedContact`
    warning (the contact along any estimated force) is not raised: the task checks the
    contact along its own normal (:func:`~.contact_rate.resolves_contact`)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnresolvedContact)
        return Gains.for_robot(
            robot, q, control_rate=control_rate, wrench=wrench, contact_stiffness=stiffness
        )


def builds_fast(
    robot: Robot,
    q: FloatArray,
    wrench: tuple[str, ...],
    stiffness: float,
    component: int,
    control_rate: float = 1000.0,
) -> bool:
    """Whether the gains at ``q`` build the force along ``wrench[component]`` at the rate
    the rule asks (``Λ / (k K_h)``, 90 % of ``FORCE_BUILD_RATE``): where the joints are
    strongly coupled, the damping's cap for the coupled loop slows the estimate
    (:meth:`~adaptive_interaction.control.Gains.for_robot`), and the force loop (19)
    oscillated (SO-101: 0.19 /s, 15 % hold error)."""
    gains = task_gains(robot, q, control_rate, wrench, stiffness)
    k_h = float(np.broadcast_to(gains.k_h, (len(wrench),))[component])
    return SLOPE / (stiffness * k_h) >= 0.9 * FORCE_BUILD_RATE


def holds_itself(robot: Robot, q: FloatArray) -> bool:
    """Whether every joint holds the arm at ``q`` against gravity with at most
    :data:`HOLDING_FRACTION` of its URDF effort limit (a limit of 0 is none). Baxter's and
    PR2's shoulders carry a gravity spring their URDFs lack: held straight out, they need
    all of their limit."""
    model = robot.model
    holding = np.abs(pin.computeGeneralizedGravity(model, model.createData(), q))
    effort = np.asarray(model.effortLimit, dtype=float)
    return bool(np.all((effort <= 0) | (holding <= HOLDING_FRACTION * effort)))


def gap(force: float, stiffness: float) -> float:
    """The start's height above the surface [m]: ``TABLE_GAP``, or three set-point
    penetrations ``3 h_d / k`` if less. The force loop approaches at ``k_f h_d = 12 h_d / k``
    [m/s] (its gain scales as ``1 / k``), so this crosses the gap in at most 0.25 s on any
    surface: with 3 mm, a 1e6 N/m surface was still 2.6 mm away after 7.5 s."""
    return min(TABLE_GAP, 3.0 * force / stiffness)


def max_shift(force: float, stiffness: float) -> float:
    """The force loop's shift bound [m]: 2 cm, or twice the gap and the set point's
    penetration if more (a 100 N/m surface at 5 N needs 5 cm: 2 cm capped it at 1.7 N)."""
    return max(0.02, 2.0 * (gap(force, stiffness) + force / stiffness))


def press_depth(force: float, stiffness: float) -> float:
    """How far past the start the tip goes when pressing [m]: the gap and three times the
    set point's penetration (the force loop's transient overshoot)."""
    return gap(force, stiffness) + 3.0 * force / stiffness


#: A press (the gap and three set-point penetrations) deeper than this fraction of the
#: reach is named as the cause when no start is found (soft surfaces deeper than this do
#: build on some arms: the UR5 at 10 N on 100 N/m, a 0.3 m press).
MAX_PRESS_FRACTION = 0.3


def explain_a_deep_press(
    reach: ArmReach, force: float, stiffness: float, error: NoTaskFound
) -> None:
    """Where no start was found and the press is deep against the reach, raise the
    surface as the cause (:class:`InvalidArgument`, ``stiffness``) instead of the search's
    "name another tip frame": h_d / k = 1 m on a 0.6 m arm is not a tip problem."""
    depth = press_depth(force, stiffness)
    if depth > MAX_PRESS_FRACTION * reach.reach:
        raise InvalidArgument(
            "stiffness",
            f"a surface on which h_d = {force:g} N is reached within the arm's reach "
            f"({reach.reach:.3g} m; a stiffer surface or a smaller force)",
            f"{stiffness:g} N/m: a press of {depth:.3g} m, and no start pose reaches it",
        ) from error
