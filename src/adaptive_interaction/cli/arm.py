"""``--robot PATH``: the contact task sized to a user's arm, the arm as it really is (a
payload, a mass error the model does not know), and the identification that answers it.

Whenever the simulated arm differs from its URDF (``--payload``, ``--mass-scale``) the run
identifies first by default (``--no-identify`` shows what the error does without it): the
15 s optimal exciting motion designed for the arm, cached by its model
(:mod:`~adaptive_interaction.scenarios.motion_cache`), then the fit, then the task.
"""

from __future__ import annotations

import dataclasses
import sys
from collections.abc import Sequence
from typing import Any

from .. import scenarios
from ..errors import InvalidArgument
from ..reference import ExcitationLimits
from ..robot import Robot, load_robot
from ..scenarios.fast_identification import first_motion
from ..simulation import Scenario
from .progress import progress_bar

#: What ``--identify-limit KEY=VALUE`` may set (the fields of ``ExcitationLimits``).
LIMIT_FIELDS = tuple(field.name for field in dataclasses.fields(ExcitationLimits))


@dataclasses.dataclass(frozen=True)
class ArmOptions:
    """What ``--robot`` and its options ask for (the parser's values, unchecked)."""

    robot: str
    tip_frame: str | None = None
    lock: Sequence[str] = ()
    tip_offset: Sequence[float] | None = None
    force: float | None = None
    stiffness: float | None = None
    duration: float | None = None
    payload: float = 0.0
    payload_center: Sequence[float] | None = None
    mass_scale: float = 1.0
    identify: bool | None = None
    identify_duration: float = 15.0
    identify_limits: Sequence[str] = ()

    @classmethod
    def of(cls, args: Any) -> ArmOptions:
        """The options of a parsed ``run`` or ``sweep`` command line."""
        names = [field.name for field in dataclasses.fields(cls)]
        given = {name: getattr(args, name) for name in names if getattr(args, name, None)}
        given.setdefault("identify", getattr(args, "identify", None))
        return cls(**{**given, "robot": args.robot})

    @property
    def model_is_wrong(self) -> bool:
        """Whether the simulated arm differs from the URDF the controller is given."""
        return self.payload > 0.0 or self.mass_scale != 1.0


def user_robot_scenario(options: ArmOptions, show_progress: bool = True) -> Scenario:
    """The contact task for a user's arm (a URDF path or a robot name), sized to it
    (:func:`~adaptive_interaction.scenarios.any_arm.arm_task`), on the arm as the options
    make it, identified first when they ask (by default whenever the model is wrong).
    The joints that do not move the tip are locked at their reference value; ``lock``
    adds ``JOINT=VALUE`` locks."""
    identify = options.model_is_wrong if options.identify is None else options.identify
    limits = excitation_limits(options.identify_limits)  # before the seconds of sizing
    arm = load_robot(
        options.robot,
        tip_frame=options.tip_frame,
        locked_joints=_lock_values(options.lock),
        lock_off_chain=True,
        tip_offset=options.tip_offset,
    )
    plant = _plant(arm, options)
    _say(
        f"{arm.name}: sizing the task (tip frame {arm.tip_frame!r}, {arm.nv} joint"
        f"{'' if arm.nv == 1 else 's'})..."
    )
    task = scenarios.arm_task(
        arm,
        name=f"{arm.name}-task",
        desired_force=scenarios.table.TABLE_FORCE if options.force is None else options.force,
        stiffness=scenarios.table.TABLE_STIFFNESS
        if options.stiffness is None
        else options.stiffness,
        duration=options.duration,
    )
    if plant is not arm:
        task = task.replace(plant_robot=plant, description=f"{task.description}; {plant.name}")
    if not identify:
        if options.model_is_wrong:
            _say(
                f"{arm.name}: the simulated arm is not its URDF ({plant.name}) and is not "
                "identified (--no-identify): the estimate reads the difference as force"
            )
        return task
    bar, update = progress_bar(f"{arm.name}: designing the identification motion", show_progress)
    try:
        motion, cached = first_motion(
            task, options.identify_duration, limits=limits, progress=update
        )
    finally:
        bar.close()
    _say(
        f"{arm.name}: identification motion "
        + ("from the cache" if cached else "designed (cached for the next run)")
        + f", {motion.duration:g} s"
    )
    return scenarios.identification_first(task, motion=motion)


def _plant(arm: Robot, options: ArmOptions) -> Robot:
    """The simulated arm: every body ``mass_scale`` times the URDF's, then the payload."""
    plant = arm
    if options.mass_scale != 1.0:
        plant = plant.with_mass_scale(options.mass_scale)
    if options.payload > 0.0:
        plant = plant.with_payload(options.payload, center=options.payload_center)
    return plant


def excitation_limits(items: Sequence[str]) -> ExcitationLimits | None:
    """``["KEY=VALUE", ...]`` (``--identify-limit``) as :class:`ExcitationLimits`
    (``None``: the defaults); a bad key or value is refused by the flag."""
    if not items:
        return None
    values: dict[str, float] = {}
    for item in items:
        key, _, value = item.partition("=")
        if key not in LIMIT_FIELDS:
            raise InvalidArgument("--identify-limit", f"KEY=VALUE with KEY in {LIMIT_FIELDS}", item)
        try:
            values[key] = float(value)
        except ValueError:
            raise InvalidArgument("--identify-limit", "KEY=VALUE with a number", item) from None
    try:
        return ExcitationLimits(**values)
    except InvalidArgument as error:
        expected = f"{error.argument} {error.expected}"
        raise InvalidArgument(
            "--identify-limit", expected, f"{error.argument}={error.received}"
        ) from None


def _lock_values(locks: Sequence[str]) -> dict[str, float | None]:
    """``["JOINT=VALUE", ...]`` (``JOINT`` alone: its reference value) as a lock request."""
    request: dict[str, float | None] = {}
    for item in locks:
        name, _, value = item.partition("=")
        if name in request:
            raise InvalidArgument("--lock", f"each joint once ({name} is given twice)", item)
        try:
            request[name] = float(value) if value else None
        except ValueError:
            raise InvalidArgument("--lock", "JOINT=VALUE with a number [rad or m]", item) from None
    return request


def _say(line: str) -> None:
    """A progress line on stderr (the search and the design take seconds to minutes)."""
    print(line, file=sys.stderr, flush=True)
