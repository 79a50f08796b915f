"""A :class:`Scenario`: one experiment, everything a run needs, in named parts.

The parts (:mod:`.scenario_parts`) validate their own fields; the scenario checks the
types of its parts and what spans several of them (the robot's size, the control rate).
A part's field is read through its part (``scenario.task.force_gain``), typed; the surface
and the set point, which every user reads, also at the top (``scenario.contact``,
``scenario.desired_force``). :meth:`Scenario.replace` and :meth:`Scenario.of` take the flat
names, so a variant is one call: ``scenario.replace(desired_force=2.0)``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._validation import check_type, integer, vector
from ..control import ContactDetection, Gains
from ..control.gains import MAX_SLOPE_STEP
from ..errors import InvalidArgument
from ..estimation import MAX_GAIN_STEP
from ..robot import Robot
from .faults import Faults
from .scenario_parts import (
    ContactTask,
    Estimation,
    Identification,
    Physics,
    Sensing,
)
from .surfaces import Surface

#: The parts of a scenario, by attribute name.
PARTS: dict[str, type] = {
    "task": ContactTask,
    "identification": Identification,
    "estimation": Estimation,
    "sensing": Sensing,
    "physics": Physics,
}
#: Which part holds each flat field name.
PART_OF: dict[str, str] = {
    f.name: part for part, kind in PARTS.items() for f in dataclasses.fields(kind)
}


@dataclass(frozen=True, eq=False)
class Scenario:
    """One experiment: robot, controller gains, the task and its parts.

    The run has an optional free-motion identification phase (``identification``), then
    the contact task (``task``). Build one from flat options with :meth:`of`.

    Attributes:
        name: Registry name.
        description: One line for listings.
        robot: The robot as the controller knows it (its URDF model).
        gains: Controller gains.
        task: :class:`~.scenario_parts.ContactTask`.
        identification: :class:`~.scenario_parts.Identification` (default: none).
        estimation: :class:`~.scenario_parts.Estimation`.
        sensing: :class:`~.scenario_parts.Sensing` (default: ideal).
        physics: :class:`~.scenario_parts.Physics`.
        faults: Faults injected into the run (:class:`~.faults.Faults`).
        contact_detection: Automatic phase switching from ``ĥ``
            (:class:`~adaptive_interaction.control.ContactDetection`): the task starts
            ``start_clearance`` above the surface in ``free_phase``, approaches, switches
            to ``task_phase`` on touch and back on loss of contact. ``None``: the task
            starts on the surface in ``task_phase``, as in the paper.
        seed: Seed of the measurement noise and of the faults (runs are reproducible).
    """

    name: str
    description: str
    robot: Robot
    gains: Gains
    task: ContactTask
    identification: Identification = field(default_factory=Identification)
    estimation: Estimation = field(default_factory=Estimation)
    sensing: Sensing = field(default_factory=Sensing)
    physics: Physics = field(default_factory=Physics)
    faults: Faults = field(default_factory=Faults)
    contact_detection: ContactDetection | None = None
    seed: int = 0

    def __post_init__(self) -> None:
        for name, kind in (("robot", Robot), ("gains", Gains), ("faults", Faults), *PARTS.items()):
            check_type(name, getattr(self, name), kind)
        check_type("contact_detection", self.contact_detection, (ContactDetection, type(None)))
        integer("seed", self.seed, minimum=0)
        for name in ("name", "description"):
            check_type(name, getattr(self, name), str)
        true = self.physics.plant_robot
        if true is not None and (true.nq, true.nv) != (self.robot.nq, self.robot.nv):
            raise InvalidArgument(
                "plant_robot",
                f"a robot of the controller's size (nq={self.robot.nq}, nv={self.robot.nv})",
                f"{true.name} (nq={true.nq}, nv={true.nv})",
            )
        if self.task.initial_guess is not None:
            guess = vector("initial_guess", self.task.initial_guess, self.robot.nq)
            object.__setattr__(self, "task", dataclasses.replace(self.task, initial_guess=guess))
        if (
            self.sensing.encoder_resolution or self.sensing.position_noise
        ) and self.robot.nq != self.robot.nv:
            raise InvalidArgument(
                "encoder_resolution",
                "no position noise on arms with continuous joints",
                self.robot.name,
            )
        if round(self.duration / self.dt) < 1:  # a run of no step has nothing to measure
            raise InvalidArgument(
                "task_duration", f"a run of at least one control period ({self.dt:g} s)",
                self.task.task_duration,
            )  # fmt: skip
        self._check_longest_period()

    def _check_longest_period(self) -> None:
        """What the controller and the observer check every step, checked here at the
        longest period the rate jitter draws, ``dt (1 + j)``, so a run cannot stop
        midway on it: ``Λ dt <= 0.5`` and ``K_O dt <= 2``."""
        jitter = self.faults.rate_jitter
        longest = self.dt * (1.0 + jitter)
        at = f"at {self.physics.control_rate:g} Hz" + (f" with {jitter:g} jitter" if jitter else "")
        slope = float(np.max(self.gains.lam))
        if slope * longest > MAX_SLOPE_STEP:
            raise InvalidArgument("gains.lam", f"Λ · dt <= {MAX_SLOPE_STEP:g} {at}", slope)
        gain = self.estimation.observer_gain
        if gain is not None and gain * longest > MAX_GAIN_STEP:
            raise InvalidArgument("observer_gain", f"K_O · dt <= {MAX_GAIN_STEP:g} {at}", gain)

    @classmethod
    def of(
        cls, name: str, description: str, robot: Robot, gains: Gains, **options: Any
    ) -> Scenario:
        """A scenario from flat options: the fields of the parts and of the scenario.

        Raises:
            InvalidArgument: An option that is no field of a scenario or of its parts.
        """
        top, parts = _split(options)
        missing = [f.name for f in dataclasses.fields(ContactTask) if f.name not in parts["task"]]
        required = [n for n in missing if ContactTask.__dataclass_fields__[n].default is _NONE]
        if required:
            raise InvalidArgument("Scenario.of", f"the task's {required}", "not given")
        built = {part: PARTS[part](**values) for part, values in parts.items() if values}
        return cls(name, description, robot, gains, **built, **top)

    def replace(self, **changes: Any) -> Scenario:
        """A copy with some fields changed: the scenario's own or its parts' (flat names).

        Raises:
            InvalidArgument: A name that is no field of a scenario or of its parts.
        """
        top, parts = _split(changes)
        for part, values in parts.items():
            if values:
                top[part] = dataclasses.replace(getattr(self, part), **values)
        return dataclasses.replace(self, **top)

    @property
    def contact(self) -> Surface:
        """The true contact surface, ``task.contact`` (read at the top level, as the public
        API promises: ``scenario.contact.normal``)."""
        return self.task.contact

    @property
    def desired_force(self) -> float:
        """The normal force set point ``h_d`` [N], ``task.desired_force``."""
        return self.task.desired_force

    @property
    def free_duration(self) -> float:
        """Duration of the free-motion phase [s] (0 without one)."""
        return self.identification.duration

    @property
    def duration(self) -> float:
        """Total simulated time [s]."""
        return self.free_duration + self.task.task_duration

    @property
    def dt(self) -> float:
        """Control period [s]."""
        return 1.0 / self.physics.control_rate

    @property
    def plant_model(self) -> Robot:
        """The true robot simulated as the plant (``plant_robot``, default ``robot``);
        ``plant`` names the engine that simulates it."""
        return self.robot if self.physics.plant_robot is None else self.physics.plant_robot


_NONE = dataclasses.MISSING
_OWN_FIELDS = ("name", "description", "robot", "gains", "faults", "contact_detection", "seed")


def _split(options: dict[str, Any]) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
    """Flat options into the scenario's own fields and each part's."""
    top: dict[str, Any] = {}
    parts: dict[str, dict[str, Any]] = {part: {} for part in PARTS}
    for key, value in options.items():
        if key in _OWN_FIELDS or key in PARTS:
            top[key] = value
        elif key in PART_OF:
            parts[PART_OF[key]][key] = value
        else:
            known = sorted([*_OWN_FIELDS, *PARTS, *PART_OF])
            raise InvalidArgument(key, f"a field of a Scenario or of its parts ({known})", key)
    return top, parts
