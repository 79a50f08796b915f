"""The phase schedule of a run: identify → approach → settle, then the contact task.

The optional free-motion stage (:class:`FreeMotionStage`) runs the exciting trajectory with
law ``free_phase`` and a rest-to-rest approach to the task start in ``approach_phase``. The
contact task (:class:`ContactTaskStage`) then follows the Cartesian path shifted along the
normal by the force loop (19). Without contact detection it starts on the surface in
``task_phase``, as in the paper; with it, it starts off the surface, holds still while ``ĥ``
settles (the tare), approaches, and switches to ``task_phase`` on touch and back on loss of
contact. With ``normal_estimation`` the normal is estimated online from ``ĥ``
(:class:`~adaptive_interaction.control.NormalEstimator`), the force loop acts along ``n̂``
and the path is projected on the estimated tangent plane
(:class:`~adaptive_interaction.reference.TangentPlanePath`). :class:`PhaseSchedule` joins
the stages and gives each control step its :class:`StepCommand`: the reference, the force
loop's shift, and the law to switch the controller to; the loop that owns the controller
applies it (the schedule reads the estimate it is given and sets nothing).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from .._validation import FloatArray
from ..control import (
    ContactDetector,
    ForceLoop,
    NormalEstimator,
    Phase,
)
from ..reference import RestToRestTour, TangentPlanePath, Tracker
from .scenario import Scenario

#: One step's reference: ``(q_d, q̇_d, q̈_d, x_d, δx_n)`` [rad, rad/s, rad/s², m, m].
StepReference = tuple[FloatArray, FloatArray, FloatArray, FloatArray, float]


class StepCommand(NamedTuple):
    """What the schedule commands for one control step.

    Attributes:
        q_d, dq_d, ddq_d: The joint reference [rad, rad/s, rad/s²] (nq,), (nv,), (nv,).
        x_d: The tip's reference [m] (3,).
        shift: The force loop's shift ``δx_n`` (19) [m].
        phase: The law to switch the controller to before this step (``None``: keep it).
        identification_ended: The exciting motion ended with the previous step (a batch
            fit of the rows so far, if the run does one, belongs before this step).
    """

    q_d: FloatArray
    dq_d: FloatArray
    ddq_d: FloatArray
    x_d: FloatArray
    shift: float
    phase: Phase | None = None
    identification_ended: bool = False


class FreeMotionStage:
    """The exciting motion, then a joint move through a pre-contact pose to the task start.

    The move passes ``approach_clearance`` off the surface above the first path point so
    that the joint-space interpolation cannot cut through the surface.

    Args:
        scenario: The experiment (its ``free_motion`` is not ``None``).
        tracker: The task's inverse kinematics (for the pre-contact pose).
        q_task: The configuration at the start of the contact path (nq,).
    """

    def __init__(self, scenario: Scenario, tracker: Tracker, q_task: FloatArray) -> None:
        free = scenario.identification.free_motion
        assert free is not None
        self.free, self.tracker = free, tracker
        pre_contact = tracker.solve(
            q_task,
            scenario.task.path.start
            - scenario.identification.approach_clearance * scenario.task.known_normal,
        )
        self.approach = RestToRestTour(
            np.array([free.final_posture, pre_contact, q_task]),
            move_duration=0.5 * scenario.identification.approach_duration,
            dwell=0.0,
            model=None if scenario.robot.nq == scenario.robot.nv else scenario.robot.model,
        )
        self.approach_phase = scenario.identification.approach_phase
        if self.approach_phase is None:
            self.approach_phase = (
                Phase.FIXED
                if scenario.identification.batch_fit
                else scenario.identification.free_phase
            )
        self.approaching = False

    @property
    def initial_configuration(self) -> FloatArray:
        """Where the run starts (nq,)."""
        return self.free.posture.copy()

    def reference(self, t: float) -> StepCommand:
        """The command at time ``t`` [s]: the exciting motion, then the approach (whose
        first step switches to the approach law and ends the identification)."""
        if t < self.free.duration:
            q_d, dq_d, ddq_d = self.free.sample(t)
            return StepCommand(q_d, dq_d, ddq_d, self.tracker.tip_position(q_d), 0.0)
        first = not self.approaching
        self.approaching = True
        q_d, dq_d, ddq_d = self.approach.sample(t - self.free.duration)
        return StepCommand(
            q_d,
            dq_d,
            ddq_d,
            self.tracker.tip_position(q_d),
            0.0,
            self.approach_phase if first else None,
            first,
        )


class ContactTaskStage:
    """The contact task: the path, the force loop (19) and, optionally, contact detection.

    Args:
        scenario: The experiment.
        tracker: The inverse kinematics that turns the tip reference into joints.
        q_task: The configuration at the start of the path (nq,).
    """

    def __init__(self, scenario: Scenario, tracker: Tracker, q_task: FloatArray) -> None:
        self.scenario, self.tracker, self.q_task = scenario, tracker, q_task
        self.normal, self.path = scenario.task.known_normal, scenario.task.path
        estimation = scenario.task.normal_estimation
        self.estimator = None if estimation is None else NormalEstimator(estimation)
        self.surface_path = None if estimation is None else TangentPlanePath(estimation.pull_rate)
        self.tip_velocity: FloatArray | None = None
        self._observes_velocity = estimation is not None and estimation.use_velocity
        self._data = scenario.robot.model.createData()
        self.loop = ForceLoop(
            self.normal,
            scenario.task.desired_force,
            scenario.task.force_gain,
            scenario.task.max_shift,
            scenario.task.force_rate_gain,
        )
        detection = scenario.contact_detection
        self.detection = detection
        self.detector = None if detection is None else ContactDetector(self.normal, detection)
        self.started = self.tared = False
        self.start_time = 0.0
        #: When the estimate was tared [s] (``None``: not, or no contact detection).
        self.tare_time: float | None = None

    def start(self, t: float) -> Phase:
        """Begin the task at time ``t`` [s]; the law it starts in."""
        detection = self.detection
        self.start_time = t
        self.loop.reset(0.0 if detection is None else -detection.start_clearance)
        if self.detector is not None:
            self.detector.reset()
        self.tracker.reset(self.q_task)
        self.started = False
        if self.estimator is not None and self.surface_path is not None:
            self.estimator.reset()
            self.loop.normal = self.estimator.normal
            self.surface_path.reset(
                self.scenario.task.path.start, self.loop.normal, self.loop.shift
            )
        return self.scenario.task.task_phase if detection is None else detection.free_phase

    def observe(self, q: FloatArray, dq: FloatArray) -> None:
        """Take the measured state (nq,), (nv,): the tip's velocity, for the normal
        estimate (only when it uses it)."""
        if not self._observes_velocity:
            return
        model, data, frame = self.scenario.robot.model, self._data, self.scenario.robot.tip_frame_id
        pin.forwardKinematics(model, data, q, dq)
        velocity = pin.getFrameVelocity(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
        self.tip_velocity = np.array(velocity.linear)

    @property
    def n_hat(self) -> FloatArray:
        """The normal the force loop acts along (3,): ``n̂`` when estimated."""
        return self.loop.normal

    @property
    def in_contact(self) -> bool:
        """Whether the controller considers itself in contact."""
        return True if self.detector is None else self.detector.in_contact

    def reference(
        self, t: float, dt: float, h_hat: FloatArray, h_hat_rate: FloatArray
    ) -> tuple[StepReference, Phase | None]:
        """The reference at time ``t`` [s] for a period ``dt`` [s], from the estimate
        ``ĥ`` (6,) [N, N m] and its rate (6,) [N/s, N m/s]; the law contact detection
        switches to (``None``: no switch)."""
        if self.surface_path is not None:
            return self._surface_reference(t, dt, h_hat, h_hat_rate)
        task_time, shift, phase = self._shift(t - self.start_time, dt, h_hat, h_hat_rate)
        self.started = True
        loop = self.loop
        x_d, velocity, acceleration = self.path.sample_shifted(
            task_time, self.normal, (shift, loop.shift_rate, loop.shift_acceleration)
        )
        q_d, dq_d, ddq_d = self.tracker.track(x_d, velocity, acceleration, dt, t)
        return (q_d, dq_d, ddq_d, x_d, shift), phase

    def _surface_reference(
        self, t: float, dt: float, h_hat: FloatArray, h_hat_rate: FloatArray
    ) -> tuple[StepReference, Phase | None]:
        """The reference on an unknown surface: ``n̂`` from ``ĥ``, the force loop along it,
        the path's motion on the estimated tangent plane."""
        assert self.estimator is not None and self.surface_path is not None
        if self.started:
            self.loop.normal = self.estimator.update(h_hat, dt, self.tip_velocity)
        task_time, shift, phase = self._shift(t - self.start_time, dt, h_hat, h_hat_rate)
        self.started = True
        loop = self.loop
        x_d, velocity, acceleration = self.surface_path.reference(
            self.scenario.task.path.sample(task_time),
            loop.normal,
            (shift, loop.shift_rate, loop.shift_acceleration),
            dt,
        )
        q_d, dq_d, ddq_d = self.tracker.track(x_d, velocity, acceleration, dt, t)
        return (q_d, dq_d, ddq_d, x_d, shift), phase

    def _shift(
        self, task_time: float, dt: float, h_hat: FloatArray, h_hat_rate: FloatArray
    ) -> tuple[float, float, Phase | None]:
        """The path time, the force loop's shift ``δx_n`` (eq. 19) and the phase switch,
        with the tare, the guarded approach and the switches of contact detection."""
        loop, detector = self.loop, self.detector
        if detector is None:
            shift = loop.update(h_hat, h_hat_rate, dt) if self.started else 0.0
            return task_time, shift, None
        settings = detector.settings
        if not self.started or task_time < settings.tare_time:
            return 0.0, loop.shift, None  # tare: hold still while ĥ settles on the bias
        if not self.tared:
            detector.tare(h_hat)
            self.tared = True
            self.tare_time = self.start_time + task_time
        was_in_contact = detector.in_contact
        phase = None
        if detector.update(h_hat, dt) != was_in_contact:
            phase = self.scenario.task.task_phase if detector.in_contact else settings.free_phase
        if detector.in_contact:
            shift = loop.update(detector.tared(h_hat), h_hat_rate, dt)
        else:
            shift = loop.approach(settings.approach_speed, dt)
        return task_time - settings.tare_time, shift, phase


class PhaseSchedule:
    """The stages of a run in order, and each control step's :class:`StepCommand`.

    Args:
        scenario: The experiment.
        tracker: The task's inverse kinematics.
        q_task: The configuration at the start of the contact path (nq,).
    """

    def __init__(self, scenario: Scenario, tracker: Tracker, q_task: FloatArray) -> None:
        self.free = (
            None
            if scenario.identification.free_motion is None
            else FreeMotionStage(scenario, tracker, q_task)
        )
        self.task = ContactTaskStage(scenario, tracker, q_task)
        self.free_steps = round(scenario.free_duration / scenario.dt)
        self.initial_configuration = (
            q_task.copy() if self.free is None else self.free.initial_configuration
        )

    def reference(
        self, k: int, t: float, dt: float, h_hat: FloatArray, h_hat_rate: FloatArray
    ) -> StepCommand:
        """The command of control step ``k`` at time ``t`` [s], period ``dt`` [s], given
        the controller's estimate ``ĥ`` (6,) and its rate ``ĥ̇`` (6,) after the last step."""
        if k < self.free_steps and self.free is not None:
            return self.free.reference(t)
        start = self.task.start(t) if k == self.free_steps else None
        reference, switch = self.task.reference(t, dt, h_hat, h_hat_rate)
        return StepCommand(*reference, switch if switch is not None else start)

    @property
    def normal(self) -> FloatArray:
        """The contact normal the controller uses now (3,) (``n̂`` when estimated)."""
        return self.task.n_hat

    def observe(self, q: FloatArray, dq: FloatArray) -> None:
        """The measured state of this step (nq,), (nv,), before :meth:`reference`."""
        self.task.observe(q, dq)

    def in_contact(self, k: int) -> bool:
        """Whether step ``k`` counts as in contact (the detector's state with detection,
        else whether the contact task runs)."""
        return k >= self.free_steps and self.task.in_contact


def initial_phase(scenario: Scenario) -> Phase:
    """The controller's phase at the start of a run."""
    if scenario.identification.free_motion is not None:
        return scenario.identification.free_phase
    if scenario.contact_detection is not None:
        return scenario.contact_detection.free_phase
    return scenario.task.task_phase
