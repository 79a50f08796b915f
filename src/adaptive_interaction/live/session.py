"""One Franka session end to end: connect, check the model, build the task, run, score.

:func:`franka_session` is what ``adaptive-interaction franka`` runs: against a real robot
at ``host``, or (``sim=True``) against :class:`~.franka_sim.SimulatedFranka` started here
with a table under the tool, whose true contact force is written into the log's ``h``.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._validation import FloatArray
from ..errors import InvalidArgument, UnreachableTarget
from ..simulation import Scenario
from ..simulation.build import build_tracker, task_start_configuration
from ..simulation.log_stream import open_records
from .fr3 import (
    TASK_DURATION,
    EndEffector,
    check_against_libfranka,
    franka_robot,
    franka_task,
    identified_first,
)
from .franka import FrankaConnection
from .franka_sim import JointDynamics, SimulatedFranka, fr3_urdf, simulated_joint_dynamics
from .loop import LiveLoop, LiveResult

#: With ``sim``: the arm starts this far above the task's start [m], the first reachable.
SIM_START_HEIGHTS = (0.05, 0.03, 0.015)


@dataclass(frozen=True)
class Session:
    """A finished session: the run, its scenario, and the true force where one is known."""

    result: LiveResult
    scenario: Scenario
    simulated: bool


def franka_session(
    host: str | None,
    out: Path,
    *,
    urdf: str | Path | None = None,
    desired_force: float = 5.0,
    stiffness: float = 5000.0,
    duration: float | None = None,
    joints: JointDynamics | None = None,
    identify: bool = False,
    payload: float = 0.0,
    realtime: bool = False,
    progress: Callable[[int, int], None] | None = None,
) -> Session:
    """Press on a table with a Franka and log it to ``out / "log"``.

    Args:
        host: The robot's address; ``None``: start the simulated FR3 here.
        out: The output folder.
        urdf: The robot's URDF; default (and with ``host=None``) franky-sim's FR3.
        desired_force: ``h_d`` [N].
        stiffness: A guess of the table's stiffness [N/m] (sizes the force loop).
        duration: The contact task's length [s] (default :data:`~.fr3.TASK_DURATION`).
        joints: The joints' dry friction, damping and rotor inertia; default the
            simulator's with ``host=None``, else the URDF's.
        identify: Identify the arm and its load in 15 s of motion first
            (:func:`~.fr3.identified_first`; designing the motion takes a minute or two).
        payload: With ``host=None``: a mass under the hand [kg] that neither the robot's
            model nor the controller's knows.
        realtime: Require a real-time kernel (libfranka's ``kEnforce``; a robot only).
    """
    simulated = host is None
    duration = TASK_DURATION if duration is None else duration
    if urdf is None:
        urdf = fr3_urdf()
    elif not Path(urdf).is_file():
        raise InvalidArgument("urdf", "an existing URDF file", str(urdf))
    if joints is None and simulated:
        joints = simulated_joint_dynamics()
    # The task is sized on the arm before anything connects (it takes seconds).
    shape = franka_robot(urdf, joints=joints)
    task = franka_task(shape, desired_force, stiffness, duration)
    if not simulated:
        assert host is not None
        connection = FrankaConnection(host, realtime=realtime)
        return _run(connection, urdf, joints, task, identify, out, progress, None)
    table = table_center(task)
    with SimulatedFranka(start_above(task), table_top=table, payload=payload) as sim:
        return _run(FrankaConnection(sim.host), urdf, joints, task, identify, out, progress, sim)


def _run(
    connection: FrankaConnection,
    urdf: str | Path,
    joints: JointDynamics | None,
    shaped: Scenario,
    identify: bool,
    out: Path,
    progress: Callable[[int, int], None] | None,
    sim: SimulatedFranka | None,
) -> Session:
    """The model with the robot's end effector, checked; the task on it; the run."""
    try:
        state: Any = connection.read_state()
        robot = franka_robot(urdf, EndEffector.of_state(state), joints=joints)
        check_against_libfranka(robot, np.array(state.q), *connection.libfranka_model(state))
        task = franka_task(
            robot,
            shaped.task.desired_force,
            shaped.task.contact.stiffness,
            shaped.task.task_duration,
        )
        if identify:
            task = identified_first(task)
        loop = LiveLoop(task, connection, out / "log", metadata={"host": connection.host})
    except BaseException:
        connection.close()
        raise
    try:
        result = loop.run(progress)
    finally:
        if sim is not None:  # (after a failure too: never in the failure's way)
            with contextlib.suppress(OSError, ValueError, InvalidArgument):
                write_true_force(loop.stream.folder, sim.contact_force())
    return Session(result, task, sim is not None)


def write_true_force(folder: Path, truth: FloatArray) -> None:
    """Write the simulator's contact force (rows ``(robot time, force (3,))``) into the
    log's ``h``, matched by robot time (the state's time stamp is the server's step)."""
    records, _ = open_records(folder, "r+")
    if len(records) == 0 or len(truth) == 0:
        return
    times = records["robot_time"]
    index = np.clip(np.searchsorted(truth[:, 0], times - 1e-9), 0, len(truth) - 1)
    matched = np.abs(truth[index, 0] - times) < 5e-4
    h = np.array(records["h"])
    h[:, :3] = np.where(matched[:, None], truth[index, 1:], np.nan)
    records["h"] = h
    records.flush()


def start_above(task: Scenario) -> FloatArray:
    """A configuration above the task's start (the first of :data:`SIM_START_HEIGHTS` the
    tool reaches held down; the start itself if none)."""
    tracker = build_tracker(task)
    start = task_start_configuration(task, tracker)
    for height in SIM_START_HEIGHTS:
        try:
            return tracker.solve(start, task.task.path.start - height * task.task.known_normal)
        except UnreachableTarget:
            continue
    return start


def table_center(task: Scenario) -> FloatArray:
    """The table's top under the task's path: the path's mean point, at the surface."""
    points = np.array([task.task.path.sample(t)[0] for t in np.linspace(0.0, task.duration, 50)])
    center = points.mean(axis=0)
    normal = task.task.known_normal
    return center - float((center - task.task.contact.point) @ normal) * normal
