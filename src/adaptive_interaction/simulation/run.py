"""Closed-loop simulation: :func:`simulate` runs a :class:`~.scenario.Scenario` and logs it.

A run is a short list of stages: build the controller, the tracker and the plant, find the
task's start configuration and check the wrench is observable there (eq. 18) (:mod:`.build`);
then, every control step, the schedule gives the reference (:mod:`.schedule`), the sensor and faults
give the measurement, the controller the torque, the plant moves, and the recorder writes
the row (:mod:`.log`).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from .._validation import FloatArray
from ..control import AdaptiveInteractionController, DriveCompensation
from ..dynamics import physical_violations
from ..errors import InvalidArgument, SimulationDiverged
from ..estimation import (
    Identification,
    IdentificationSamples,
    aligned_samples,
    guarded_identification,
    identification_cutoff,
)
from ..estimation.offline_fit import stacked_regressor
from ..reference import Tracker
from ..robot import Robot
from .build import build_controller, build_plant, prepare
from .faults import Disturbances
from .log import Log, Recorder
from .monitors import Monitors
from .plant import Plant, coulomb_velocity_of
from .scenario import Scenario
from .schedule import PhaseSchedule
from .sensing import Sensor

ProgressCallback = Callable[[int, int], None]
#: ``simulate`` reports progress every this many control steps (and at the end).
PROGRESS_EVERY = 100
#: Called every control step as ``monitor(t, q, h, h_hat, phase)`` (e.g. a live viewer).
StepMonitor = Callable[[float, FloatArray, FloatArray, FloatArray, str], None]


def _check_arguments(
    scenario: object, progress: object, controller: object, monitor: object
) -> None:
    """:func:`simulate`'s arguments, refused up front (not a hundred steps in)."""
    if isinstance(scenario, str):  # a registered name: the registry is a layer above
        raise InvalidArgument(
            "scenario",
            f"an adaptive_interaction Scenario (ai.scenarios.get({scenario!r}) builds it)",
            repr(scenario),
        )
    if not isinstance(scenario, Scenario):
        raise InvalidArgument(
            "scenario", "an adaptive_interaction Scenario", type(scenario).__name__
        )
    for name, value in (("progress", progress), ("monitor", monitor)):
        if value is not None and not callable(value):
            raise InvalidArgument(name, "a callable or None", repr(value))
    if controller is None:
        return
    if not isinstance(controller, AdaptiveInteractionController):
        raise InvalidArgument(
            "controller", "an AdaptiveInteractionController or None", type(controller).__name__
        )
    mismatch = _arm_mismatch(controller.robot, scenario.robot)
    if mismatch:
        raise InvalidArgument(
            "controller",
            f"a controller of the scenario's robot {scenario.robot.name} "
            f"(nq = {scenario.robot.nq}, nv = {scenario.robot.nv}, tip {scenario.robot.tip_frame})",
            f"one whose arm differs: {mismatch}",
        )


def _arm_mismatch(robot: Robot, expected: Robot) -> str:
    """How ``robot``'s kinematics differ from ``expected``'s ("" if they do not): sizes,
    joint names, joint placements or the tip frame (to 1e-12). Inertias may differ (a
    controller's model is its estimate)."""
    model, other = robot.model, expected.model
    if (model.nq, model.nv) != (other.nq, other.nv):
        return f"nq = {model.nq}, nv = {model.nv}"
    if list(model.names) != list(other.names):
        return f"joints {list(model.names)[1:]}"
    placements = zip(model.names, model.jointPlacements, other.jointPlacements, strict=True)
    for name, mine, theirs in placements:
        if not mine.isApprox(theirs, 1e-12):
            return f"the placement of joint {name}"
    tip, other_tip = model.frames[robot.tip_frame_id], other.frames[expected.tip_frame_id]
    if robot.tip_frame != expected.tip_frame or not tip.placement.isApprox(
        other_tip.placement, 1e-12
    ):
        return f"tip {robot.tip_frame} at {tip.placement.translation}"
    return ""


def simulate(
    scenario: Scenario,
    progress: ProgressCallback | None = None,
    controller: AdaptiveInteractionController | None = None,
    monitor: StepMonitor | None = None,
) -> Log:
    """Run a scenario in closed loop and record it.

    Args:
        scenario: The experiment.
        progress: Called as ``progress(done, total)`` every :data:`PROGRESS_EVERY` control
            steps and after the last.
        controller: A controller to use instead of :func:`build_controller`'s (e.g. one
            with custom initial estimates); it is reset first.
        monitor: Called every control step with ``(t, q, h, ĥ, phase)``; see
            :func:`adaptive_interaction.analysis.viz.live_monitor`.

    Returns:
        The :class:`~.log.Log` of the run (one row per control step).

    Raises:
        SimulationDiverged: The state or the torque became non-finite; its ``log`` holds
            the rows recorded before the failing step.
    """
    _check_arguments(scenario, progress, controller, monitor)
    plant = build_plant(scenario)
    # The controller's friction law is the plant's nominal one (its F_c is the URDF's).
    ctrl = (
        build_controller(scenario, coulomb_velocity_of(plant)) if controller is None else controller
    )
    tracker, q_task = prepare(scenario, ctrl)
    run = _Run(scenario, ctrl, tracker, q_task, plant)
    k = 0
    try:
        for start in range(0, run.steps, PROGRESS_EVERY):  # no per-step test for progress
            stop = min(start + PROGRESS_EVERY, run.steps)
            for k in range(start, stop):
                run.step(k, monitor)
            if progress is not None:
                progress(stop, run.steps)
    except SimulationDiverged as error:  # the rows before it, kept for a look
        error.log = run.recorder.finish({"scenario": scenario.name, "failed_at": k}, k)
        raise
    run.monitors.finish(run.steps, run.schedule.task.tare_time)
    metadata = run_metadata(scenario, ctrl, run.schedule)
    # The drives' gains the run identified and compensated (None: taken as exact).
    metadata["drive_gains"] = None if run.drives is None else run.drives.gains.tolist()
    deviation = run.drive_deviation
    metadata["drive_deviation"] = None if deviation is None else deviation.tolist()
    return run.recorder.finish(metadata)


def batch_identification(
    ctrl: AdaptiveInteractionController,
    rows: dict[str, FloatArray],
    end: int,
    torque_accuracy: float = 0.0,
) -> tuple[Identification, IdentificationSamples]:
    """The guarded least-squares identification of the first ``end`` rows, and the
    conditioned samples it fitted.

    ``rows`` holds ``t``, ``tau``, the reference ``ddq_d`` and the *measured* ``q``, ``dq``
    (what the controller saw, sensor noise and faults included). The samples are
    zero-phase filtered at a cutoff from the reference's spectrum and aligned for the
    measurement delay the data shows (:func:`~adaptive_interaction.estimation.
    aligned_samples`); the fit starts from
    the controller's current ``π̂`` (physical with the log-Cholesky law, else the URDF's
    values) and replaces it only if it predicts held-out torque better
    (:func:`~adaptive_interaction.estimation.guarded_identification`); with a
    ``torque_accuracy`` above 0 the drives' gains are fitted with it.
    """
    times = rows["t"][:end]
    model, regressor = ctrl.model, ctrl.regressor
    samples = aligned_samples(
        regressor,
        (times, rows["q"][:end], rows["dq"][:end], rows["tau"][:end]),
        identification_cutoff(times, rows["ddq_d"][:end]),
        model=model,
        drive_gains=torque_accuracy > 0.0,
    )
    current = ctrl.theta_hat.copy()
    start = regressor.true_parameters() if physical_violations(regressor, current) else current
    identification = guarded_identification(
        regressor, samples, current, start=start, torque_accuracy=torque_accuracy
    )
    return identification, samples


def boxed_fit(
    ctrl: AdaptiveInteractionController,
    identification: Identification,
    samples: IdentificationSamples,
) -> FloatArray:
    """An accepted fit's ``π̂`` in the controller's parameter box, as law (8) would keep it.

    Where the fit leaves the box there are two ways back: its projection onto the box,
    and the point toward it from the current ``π̂`` that the box allows
    (:meth:`~adaptive_interaction.control.Safeguards.toward`, physical where both ends
    are). The projection moves the parameters it clips without those they are correlated
    with (Tiago's torso Coulomb friction clamped to the box's 1 N: held-out torque error
    0.63 to 4.1 N m, the step: 0.16); the step stops at the first face it meets (the
    xArm7 under 1e-3 rad/s: 3.3 N off the 5 N set point, the projection: 0.26 %). Of the
    two inside the box (and physical with the log-Cholesky law), the one that predicts
    the fitted samples' torque better is kept.
    """
    safeguards, fit = ctrl.safeguards, identification.parameters
    projected = safeguards.in_box(fit)
    if np.array_equal(projected, fit):
        return projected
    candidates = [safeguards.toward(ctrl.theta_hat, fit), projected]
    candidates = [
        c
        for c in candidates
        if np.array_equal(safeguards.in_box(c), c)
        and not (ctrl.parametrization == "log-cholesky" and physical_violations(ctrl.regressor, c))
    ]
    if not candidates:
        return safeguards.in_box(ctrl.theta_hat)
    W = stacked_regressor(ctrl.regressor, samples.q, samples.dq, samples.ddq, samples.coulomb)
    gains = identification.drive_gains
    tau = (samples.tau if gains is None else samples.tau * gains).ravel()
    return min(candidates, key=lambda c: float(np.sum((W @ c - tau) ** 2)))


class _Run:
    """The state of one closed-loop run and its control step."""

    def __init__(
        self,
        scenario: Scenario,
        ctrl: AdaptiveInteractionController,
        tracker: Tracker,
        q_task: FloatArray,
        plant: Plant,
    ) -> None:
        self.scenario, self.ctrl = scenario, ctrl
        self.steps = round(scenario.duration / scenario.dt)
        sizes = {"nq": scenario.robot.nq, "nv": scenario.robot.nv, "n_params": ctrl.n_params}
        self.recorder = Recorder(self.steps, sizes)
        self.monitors = Monitors(scenario, ctrl, self.recorder)
        self.schedule = PhaseSchedule(scenario, tracker, q_task)
        self.q_task = q_task
        if (
            scenario.identification.free_motion is None
        ):  # the task starts now: can its force be sensed?
            self.monitors.model_bound.check_sensing(q_task, self.schedule.task.detector is not None)
        plant.reset(self.schedule.initial_configuration)
        self.plant = plant
        self.sensor = Sensor(
            scenario.sensing.encoder_resolution,
            scenario.sensing.position_noise,
            scenario.sensing.velocity_noise,
            scenario.seed,
        )
        self.disturbances = Disturbances(scenario.faults, scenario.seed, plant)
        self.h = np.zeros(6)
        self.t = 0.0
        self.dt = scenario.dt  # (a property of the scenario's parts: read once)
        faults = scenario.faults
        self.jitter = faults.rate_jitter != 0.0
        self.moves_plant = faults.surface_step is not None or faults.payload_change is not None
        self.delays = faults.measurement_delay > 0
        self.drive_error = faults.drive_error is not None
        self.k = 0
        #: The drives' identified gains, once a batch fit has found them, and their
        #: standard deviations.
        self.drives: DriveCompensation | None = None
        self.drive_deviation: FloatArray | None = None
        #: The measured state per step, kept for ``batch_fit`` only (what the controller saw).
        self.measured: dict[str, FloatArray] | None = None
        if scenario.identification.batch_fit:
            self.measured = {
                "q": np.zeros((self.steps, scenario.robot.nq)),
                "dq": np.zeros((self.steps, scenario.robot.nv)),
            }

    def _identification_ended(self) -> None:
        """As the exciting motion ends: the excitation report, then (``batch_fit``) ``π̂``
        from the least-squares fit of the rows recorded so far."""
        self.monitors.identification_ended()
        if self.scenario.identification.batch_fit:
            assert self.measured is not None
            rows = {**self.recorder.arrays, **self.measured}
            accuracy = self.scenario.estimation.torque_accuracy
            identification, samples = batch_identification(self.ctrl, rows, self.k, accuracy)
            self.monitors.identified(identification, self.k)
            if identification.drive_gains is not None:
                self.drives = DriveCompensation(identification.drive_gains)
                self.drive_deviation = identification.drive_deviation
            if identification.accepted:
                self.ctrl.theta_hat = boxed_fit(self.ctrl, identification, samples)
        tared = self.schedule.task.detector is not None
        self.monitors.model_bound.check_sensing(self.q_task, tared, stacklevel=6)

    def step(self, k: int, monitor: StepMonitor | None) -> None:
        """Control step ``k``: reference, measurement, torque, plant, row."""
        ctrl, t = self.ctrl, self.t
        self.k = k
        dt = self.disturbances.period(self.dt) if self.jitter else self.dt
        if self.moves_plant:  # (only these faults need the call: ~0.3 µs a step)
            self.plant = self.disturbances.plant_at(t, self.plant)
        plant = self.plant
        q, dq = plant.q, plant.dq
        q_measured, dq_measured = self.sensor.measure(q, dq)
        if self.delays:
            q_measured, dq_measured = self.disturbances.delayed(q_measured, dq_measured)
        if self.measured is not None:
            self.measured["q"][k], self.measured["dq"][k] = q_measured, dq_measured
        self.schedule.observe(q_measured, dq_measured)
        command = self.schedule.reference(k, t, dt, ctrl.h_hat, ctrl.h_hat_rate)
        if command.phase is not None:
            ctrl.phase = command.phase
        if command.identification_ended:
            self._identification_ended()
        q_d, dq_d, ddq_d, x_d, shift = command[:5]
        self.recorder.arrays["theta_hat"][k] = ctrl.theta_hat
        tau = ctrl.step(q_measured, dq_measured, q_d, dq_d, ddq_d, dt)
        self.monitors.record(k, q_measured, dq_measured, tau, dt, (q_d, dq_d, ddq_d))
        if self.drives is not None:  # the command that makes the drives deliver tau
            tau = self.drives.command(tau)
        h = plant.contact_wrench(self.h)
        rows = self.recorder.arrays  # the preallocated rows, written in place
        rows["t"][k], rows["q"][k], rows["dq"][k] = t, q, dq
        rows["q_d"][k], rows["dq_d"][k], rows["ddq_d"][k] = q_d, dq_d, ddq_d
        rows["tau"][k], rows["x"][k], rows["x_d"][k] = tau, plant.tip_position(), x_d
        rows["h"][k], rows["h_hat"][k], rows["shift"][k] = h, ctrl.h_hat, shift
        rows["in_contact"][k], rows["n_hat"][k] = self.schedule.in_contact(k), self.schedule.normal
        rows["phase"][k] = ctrl.phase.value
        if monitor is not None:
            monitor(t, q, h, rows["h_hat"][k], rows["phase"][k])
        delivered = self.disturbances.delivered(tau, q) if self.drive_error else tau
        try:  # (the plant refuses a step that makes its state non-finite)
            plant.step(delivered, dt)
        except SimulationDiverged as error:
            raise SimulationDiverged(f"simulate: at t = {t + dt:.4f} s, {error}") from error
        self.t = t + dt
        # A plant that does not check itself (the built-in ones do): both sums of squares
        # are >= 0, so their sum is finite iff both are.
        if not getattr(plant, "checks_state", False) and not math.isfinite(
            float(plant.q @ plant.q) + float(plant.dq @ plant.dq)
        ):
            raise SimulationDiverged(
                f"simulate: the plant state became non-finite at t = {self.t:.4f} s"
            )


def run_metadata(
    scenario: Scenario, ctrl: AdaptiveInteractionController, schedule: PhaseSchedule
) -> dict[str, object]:
    """The metadata of a run's log: the scenario, the arm, the contact, the estimate's tare."""
    detector = schedule.task.detector
    return {
        "scenario": scenario.name,
        "robot": scenario.robot.name,
        "plant": scenario.physics.plant,
        # The smooth Coulomb sign's velocity scale the controller used [rad/s] (the plant's).
        "coulomb_velocity": np.broadcast_to(
            ctrl.regressor.coulomb_velocity, (scenario.robot.nv,)
        ).tolist(),
        "parameter_names": list(ctrl.regressor.parameter_names),
        "wrench": list(ctrl.wrench),
        "contact_normal": scenario.task.contact.normal.tolist(),
        "contact_point": scenario.task.contact.point.tolist(),
        "contact_stiffness": scenario.task.contact.stiffness,
        "desired_force": scenario.task.desired_force,
        "free_duration": scenario.free_duration,
        "dt": scenario.dt,
        "window": scenario.task.window,
        "tare": [] if detector is None else detector.bias.tolist(),
    }
