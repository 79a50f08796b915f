"""The live loop: a scenario's schedule and controller on a robot's torque interface.

:func:`run_live` runs the same experiment as :func:`~adaptive_interaction.simulation.
simulate` (the same controller, tracker and :class:`~adaptive_interaction.simulation.
schedule.PhaseSchedule`), with the state read from a :class:`~.connection.Connection`
instead of a simulated plant. Each cycle: read the state (its robot time stamp), the
schedule's reference, the controller's torque, minus the robot's own gravity compensation,
saturated and rate-limited (:class:`~.limits.CommandLimits`), guarded
(:class:`~.limits.Guards`), written; the row is streamed to disk
(:class:`~adaptive_interaction.simulation.log_stream.LogStream`).

Before the experiment a rest-to-rest joint move brings the arm from where it is to the
experiment's start, the estimates frozen (``Phase.FIXED``). A two-phase run (identify,
then press) ends the motion as the exciting trajectory ends, so that the robot holds itself
while the least-squares fit runs (a fit takes longer than a cycle), then resumes.

The garbage collector is frozen and disabled in the loop
(:func:`~.timing.no_collection`).
"""

from __future__ import annotations

import contextlib
import gc
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from .._validation import FloatArray, check_type
from ..control import AdaptiveInteractionController, DriveCompensation, Phase
from ..errors import (
    AdaptiveInteractionError,
    IdentificationRejected,
    InvalidArgument,
    LiveRunFailed,
    SafetyStop,
)
from ..estimation.stiction import stiction_bounds
from ..reference import RestToRestTour
from ..simulation import Scenario
from ..simulation.build import build_controller, prepare
from ..simulation.log_stream import LogStream, open_records
from ..simulation.run import batch_identification, boxed_fit, run_metadata
from ..simulation.schedule import PhaseSchedule
from .connection import Connection, RobotState
from .limits import FRANKA_TORQUE_RATE, CommandLimits, Guards, default_guards
from .timing import TimingReport, command_lags, no_collection

#: Peak joint speed of the move to the experiment's start [rad/s] (the farthest joint's).
HOMING_SPEED = 0.25
#: Shortest move to the start [s]; the rest before it and after it [s].
HOMING_MIN_DURATION, HOMING_REST = 1.0, 0.5
#: A quintic rest-to-rest move's peak speed over its mean.
QUINTIC_PEAK = 1.875
#: A cycle that took longer than this many periods of robot time ends the run: the robot
#: went away (libfranka's own reflex stops a real one after a few missed commands).
MAX_GAP_PERIODS = 100


@dataclass(frozen=True)
class LiveResult:
    """What a live run produced.

    Attributes:
        log_path: The folder the log streamed to (``Log.load`` reads it).
        timing: The cycles' compute time and missed cycles.
        cycles: Experiment cycles recorded.
    """

    log_path: Path
    timing: TimingReport
    cycles: int


class LiveLoop:
    """One live run of ``scenario`` on ``connection`` (see the module docstring).

    Args:
        scenario: The experiment (its robot is the connected robot's model).
        connection: The robot.
        folder: Where the log streams to.
        guards: The run's guards; default :meth:`Guards.around` the task's path, 0.15 m
            and 1 rad/s.
        rate: The command's rate limit [N m/s].
        metadata: Added to the log's metadata.
    """

    def __init__(
        self,
        scenario: Scenario,
        connection: Connection,
        folder: str | Path,
        guards: Guards | None = None,
        rate: float = FRANKA_TORQUE_RATE,
        metadata: dict[str, object] | None = None,
    ) -> None:
        _check_robot(scenario, connection)
        self.scenario, self.connection = scenario, connection
        ctrl = build_controller(scenario)
        tracker, q_task = prepare(scenario, ctrl)
        self.ctrl, self.tracker = ctrl, tracker
        self.schedule = PhaseSchedule(scenario, tracker, q_task)
        self.limits = CommandLimits(connection.torque_limit, rate, connection.period)
        self.guards = guards or default_guards(self.schedule, scenario, tracker)
        robot = scenario.robot
        self._model, self._data, self._tip = (
            robot.model,
            robot.model.createData(),
            robot.tip_frame_id,
        )
        self.steps = round(scenario.duration / scenario.dt)
        sizes = {"nq": robot.nq, "nv": robot.nv, "n_params": ctrl.n_params}
        meta = {**run_metadata(scenario, ctrl, self.schedule), "plant": "live", **(metadata or {})}
        self.stream = LogStream(folder, sizes, meta)
        self._columns = {name: self.stream.rows[name] for name in self.stream.dtype.names or ()}
        self._columns["h"][:] = np.nan  # no true force on a robot (a simulator's is merged in)
        free = scenario.identification.free_motion
        self._fit_rows = (
            {key: np.zeros((self.steps, robot.nv)) for key in ("q", "dq", "tau", "ddq_d")}
            if scenario.identification.batch_fit and free is not None
            else None
        )
        self._fit_pending = False
        #: The drives' gains once a two-phase run's fit has identified them.
        self.drives: DriveCompensation | None = None
        self._command = np.zeros(robot.nv)
        self._torque = np.zeros(robot.nv)
        self.k = 0
        self.homing_cycles = 0

    def run(self, progress: Callable[[int, int], None] | None = None) -> LiveResult:
        """Home, run the experiment, finish; on any failure stop the robot, keep the log,
        and raise :class:`~adaptive_interaction.errors.LiveRunFailed` from the cause."""
        try:
            with no_collection():
                state = self.connection.start()
                self.limits.reset(state.commanded)
                self._home(state)
                self._experiment(progress)
                self.connection.finish()
        except (Exception, KeyboardInterrupt) as error:
            self._stop_robot()
            path = self._close({"completed": False, "failure": f"{type(error).__name__}: {error}"})
            reason = "interrupted (Ctrl-C)" if isinstance(error, KeyboardInterrupt) else str(error)
            raise LiveRunFailed(
                f"the live run stopped at cycle {self.k}: {reason}", path, self.stream.cycles
            ) from error
        self.connection.close()
        path = self._close({"completed": True})
        return LiveResult(path, self.timing(), self.stream.cycles)

    def timing(self) -> TimingReport:
        """The report of the cycles on disk."""
        records, _ = open_records(self.stream.folder)
        lags = command_lags(records["command"], records["commanded"]) if len(records) else None
        return TimingReport.of(
            records["compute_time"], records["gap"], self.connection.period, lags
        )

    def _home(self, state: RobotState) -> None:
        """The frozen-estimate joint move from the measured ``q`` to the experiment's start."""
        start = self.schedule.initial_configuration
        distance = float(np.max(np.abs(start - state.q)))
        duration = max(HOMING_MIN_DURATION, QUINTIC_PEAK * distance / HOMING_SPEED)
        tour = RestToRestTour(
            np.array([state.q.copy(), start]), move_duration=duration, dwell=HOMING_REST
        )
        phase, self.ctrl.phase = self.ctrl.phase, Phase.FIXED
        begin, previous = state.time, state.time
        while state.time - begin < duration + 2 * HOMING_REST:  # rest, move, rest
            dt = self._period(state.time - previous)
            q_d, dq_d, ddq_d = tour.sample(state.time - begin)
            tau = self.ctrl.step(state.q, state.dq, q_d, dq_d, ddq_d, dt)
            self._send(tau, state)
            self.homing_cycles += 1
            previous = state.time
            state = self.connection.read()
        self.ctrl.phase = phase
        self._state = state

    def _experiment(self, progress: Callable[[int, int], None] | None) -> None:
        """The scenario's cycles, until its duration of robot time has passed."""
        state, schedule, ctrl, columns = self._state, self.schedule, self.ctrl, self._columns
        begin, previous = state.time, state.time
        duration, k, period = self.scenario.duration, 0, self.connection.period
        while True:
            started = time.perf_counter()
            t, gap = state.time - begin, state.time - previous
            dt = self._period(gap)
            schedule.observe(state.q, state.dq)
            command = schedule.reference(k, t, dt, ctrl.h_hat, ctrl.h_hat_rate)
            if command.phase is not None:
                ctrl.phase = command.phase
            # The fit of a two-phase run waits for this cycle's write (it takes longer).
            self._fit_pending = command.identification_ended and self._fit_rows is not None
            q_d, dq_d, ddq_d, x_d, shift = command[:5]
            i = self.stream.next_row()
            columns["theta_hat"][i] = ctrl.theta_hat
            tau = ctrl.step(state.q, state.dq, q_d, dq_d, ddq_d, dt)
            if self.drives is not None:  # the command that makes the drives deliver tau
                tau = self.drives.command(tau)
            tip = self._send(tau, state, t)
            columns["compute_time"][i] = time.perf_counter() - started
            columns["t"][i], columns["robot_time"][i], columns["gap"][i] = t, state.time, gap
            columns["q"][i], columns["dq"][i] = state.q, state.dq
            columns["q_d"][i], columns["dq_d"][i], columns["ddq_d"][i] = q_d, dq_d, ddq_d
            columns["tau"][i], columns["command"][i] = tau, self._command
            columns["commanded"][i], columns["gravity"][i] = state.commanded, state.gravity
            columns["x"][i], columns["x_d"][i], columns["shift"][i] = tip, x_d, shift
            columns["h_hat"][i], columns["n_hat"][i] = ctrl.h_hat, schedule.normal
            columns["in_contact"][i], columns["phase"][i] = schedule.in_contact(k), ctrl.phase.value
            self.stream.commit()  # (a full chunk goes to disk now: after the command's write)
            if self._fit_rows is not None and k < self.steps:
                rows = self._fit_rows
                rows["q"][k], rows["dq"][k], rows["tau"][k], rows["ddq_d"][k] = (
                    state.q,
                    state.dq,
                    tau,
                    ddq_d,
                )
            k += 1
            self.k = k
            if progress is not None and k % 500 == 0:
                progress(min(k, self.steps), self.steps)
            if t + dt >= duration - 0.5 * self.scenario.dt:
                break
            if self._fit_pending:
                # The first state after the pause is the next cycle's, one period on in the
                # experiment's time: the pause is not the experiment's.
                state = self._identify(state)
                begin, previous = state.time - (t + period), state.time - period
                continue
            previous = state.time
            state = self.connection.read()
        if progress is not None:
            progress(self.steps, self.steps)

    def _send(self, tau: FloatArray, state: RobotState, t: float | None = None) -> FloatArray:
        """Check the guards, write ``τ − g_robot`` limited; return the tip position (3,)."""
        if not np.all(np.isfinite(tau)):
            raise SafetyStop(f"the controller's torque is not finite: {tau}")
        model, data = self._model, self._data
        pin.forwardKinematics(model, data, state.q)
        tip = pin.updateFramePlacement(model, data, self._tip).translation
        # (the move to the start begins wherever the arm stands: no box before the task)
        self.guards.check(state.dq, tip, state.time if t is None else t, box=t is not None)
        np.subtract(tau, state.gravity, out=self._torque)
        self.connection.write(self.limits.apply(self._torque, self._command))
        return tip

    def _period(self, gap: float) -> float:
        """The step's period [s]: the robot-time gap (its own period on the first cycle,
        whose gap is 0)."""
        period = self.connection.period
        if gap > MAX_GAP_PERIODS * period or gap < 0.0:
            raise AdaptiveInteractionError(
                f"the robot's clock jumped {gap:.3f} s between two states: it stopped serving"
            )
        return gap if gap > 0.0 else period

    def _identify(self, state: RobotState) -> RobotState:
        """End the motion (the robot holds itself), fit, and resume torque control."""
        self._fit_pending = False
        self.connection.finish()
        self.stream.flush()
        assert self._fit_rows is not None
        records, _ = open_records(self.stream.folder)
        # The rows of the motion: not this cycle's, the approach's first (as simulate).
        end = self.k - 1
        rows = {**{key: value[:end] for key, value in self._fit_rows.items()}, "t": records["t"]}
        accuracy = self.scenario.estimation.torque_accuracy
        identification, samples = batch_identification(self.ctrl, rows, end, accuracy)
        if identification.drive_gains is not None:
            self.drives = DriveCompensation(identification.drive_gains)
        if identification.accepted:
            self.ctrl.theta_hat = boxed_fit(self.ctrl, identification, samples)
        else:
            warnings.warn(
                IdentificationRejected(
                    f"{self.scenario.name}: the least-squares fit of the free motion predicts "
                    "held-out torque no better than the current estimate (weighted RMS "
                    f"{identification.held_out_fit:.3g} against "
                    f"{identification.held_out_prior:.3g}): the run keeps the current estimate"
                ),
                stacklevel=2,
            )
        self.stream.metadata["identification"] = {
            "accepted": bool(identification.accepted),
            "held_out_prior": identification.held_out_prior,
            "held_out_fit": identification.held_out_fit,
            "drive_gains": None
            if identification.drive_gains is None
            else identification.drive_gains.tolist(),
        }
        state = self.connection.start()
        self.limits.reset(state.commanded)
        gc.collect()  # the fit's garbage, while the loop is paused
        return state

    def _stop_robot(self) -> None:
        """A clean finish after a failure: zero torque, motion finished, connection closed."""
        for action in (self.connection.finish, self.connection.close):
            with contextlib.suppress(Exception):  # the robot may be gone: stop what is left
                action()

    def _close(self, metadata: dict[str, object]) -> Path:
        """Flush the stream and fill the columns computed after the run (``h_bound``)."""
        detector = self.schedule.task.detector
        path = self.stream.close(
            {
                **metadata,
                "cycles": self.stream.cycles,
                "homing_cycles": self.homing_cycles,
                "tare": [] if detector is None else detector.bias.tolist(),
            }
        )
        # The log is on disk already: a bound that cannot be computed leaves it at zero.
        with contextlib.suppress(np.linalg.LinAlgError, ValueError):
            _write_stiction_bounds(path, self.ctrl)
        return path


def _check_robot(scenario: Scenario, connection: Connection) -> None:
    """A scenario and a connection that fit: a :class:`Connection`, the robot's control
    period, a torque limit per joint."""
    check_type("scenario", scenario, Scenario)
    for name in ("start", "read", "write", "finish", "close"):
        if not callable(getattr(connection, name, None)):
            raise InvalidArgument(
                "connection", f"a Connection (with {name}())", type(connection).__name__
            )
    if abs(scenario.dt - connection.period) > 1e-12:
        raise InvalidArgument(
            "scenario", f"a control period of the robot's {connection.period:g} s",
            f"dt = {scenario.dt:g} s",
        )  # fmt: skip
    if np.shape(connection.torque_limit) != (scenario.robot.nv,):
        raise InvalidArgument(
            "connection", f"torque limits for the {scenario.robot.nv} joints of "
            f"{scenario.robot.name}", np.shape(connection.torque_limit),
        )  # fmt: skip


def _write_stiction_bounds(
    folder: Path, ctrl: AdaptiveInteractionController, chunk: int = 5000
) -> None:
    """``h_bound`` of the recorded rows (:func:`~adaptive_interaction.estimation.
    stiction_bound` with the model's Coulomb friction), a chunk at a time."""
    records, _ = open_records(folder, "r+")
    friction = np.asarray(ctrl.model.friction, dtype=float)
    if len(records) == 0 or not np.any(friction > 0):
        return
    columns = list(ctrl.wrench_indices)
    scale = ctrl.regressor.coulomb_velocity
    for begin in range(0, len(records), chunk):
        rows = records[begin : begin + chunk]
        jacobians = np.array([ctrl.wrench_jacobian(q) for q in rows["q"]])
        frictions = np.broadcast_to(friction, rows["dq"].shape)
        values = rows["h_bound"]
        values[:, columns] = stiction_bounds(jacobians, frictions, rows["dq"], scale)
        records["h_bound"][begin : begin + chunk] = values
    records.flush()


def run_live(
    scenario: Scenario,
    connection: Connection,
    folder: str | Path,
    guards: Guards | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> LiveResult:
    """Run ``scenario`` on ``connection``, streaming the log to ``folder`` (:class:`LiveLoop`
    with its default rate limit)."""
    return LiveLoop(scenario, connection, folder, guards).run(progress)
