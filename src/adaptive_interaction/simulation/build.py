"""What a run is built from: the controller, the inverse kinematics and the plant of a
:class:`~.scenario.Scenario`, and the task's start configuration, checked before the run
(the wrench observable there, eq. 18, and the contact normal among its forces)."""

from __future__ import annotations

import dataclasses

import numpy as np

from .._validation import FloatArray
from ..control import AdaptiveInteractionController
from ..dynamics.regressor import Regressor
from ..errors import InvalidArgument, NotObservable
from ..reference import ClosedLoopIK, InverseKinematics, Tracker, two_link_ik
from .plant import COULOMB_VELOCITY, PinocchioPlant, Plant
from .scenario import Scenario
from .schedule import initial_phase
from .surfaces import Surface


def build_controller(
    scenario: Scenario, coulomb_velocity: float | FloatArray = COULOMB_VELOCITY
) -> AdaptiveInteractionController:
    """The controller a scenario runs: its regressor on the controller's robot model, whose
    smooth Coulomb sign has the velocity scale ``coulomb_velocity`` [rad/s] (float or (nv,);
    :func:`simulate` passes the plant's, :func:`~.plant.coulomb_velocity_of`)."""
    return AdaptiveInteractionController(
        Regressor(scenario.robot, coulomb_velocity=coulomb_velocity),
        wrench=scenario.estimation.wrench,
        gains=scenario.gains,
        initial_parameters=scenario.estimation.initial_parameters,
        phase=initial_phase(scenario),
        safeguards=scenario.estimation.safeguards,
        parametrization=scenario.estimation.parametrization,
        relinearization=scenario.estimation.log_cholesky_relinearization,
    )


def build_tracker(scenario: Scenario) -> Tracker:
    """The inverse kinematics a scenario uses: exact position IK (in closed form for a
    planar two-link arm, :func:`~adaptive_interaction.reference.two_link_ik`), or CLIK with
    the tool orientation."""
    if scenario.task.tool_orientation is None:
        exact = InverseKinematics(scenario.robot, scenario.task.ik_axes)
        return two_link_ik(scenario.robot, exact.axes) or exact
    return ClosedLoopIK(
        scenario.robot,
        scenario.task.tool_orientation,
        posture=scenario.task.initial_guess,
        held=scenario.task.held_orientation,
        tool_axis=scenario.task.tool_axis,
        position_axes=scenario.task.ik_axes or (0, 1, 2),
    )


def build_plant(scenario: Scenario) -> Plant:
    """The plant a scenario simulates: the true robot (``scenario.plant_model``), the true
    surface (the fault's stiffness factor applied), the plant's integrator and substeps,
    on the scenario's engine (``scenario.physics.plant``: ``"pinocchio"`` or ``"mujoco"``).

    Raises:
        InvalidArgument: ``plant="mujoco"`` without the ``mujoco`` package installed.
    """
    faults, contact = scenario.faults, scenario.task.contact
    # The surface's friction: the scenario's option, else the contact plane's own.
    friction = scenario.task.surface_friction or contact.friction
    if faults.stiffness_factor != 1.0 or friction != contact.friction:
        contact = dataclasses.replace(
            contact, stiffness=contact.stiffness * faults.stiffness_factor, friction=friction
        )
    if scenario.physics.plant == "mujoco":
        return _mujoco_plant(scenario, contact)
    return PinocchioPlant(
        scenario.plant_model,
        contact,
        integrator=scenario.physics.integrator,
        torque_saturation=faults.torque_saturation,
        substeps=scenario.physics.physics_substeps,
    )


def require_engine(plant: str) -> None:
    """Raise :class:`InvalidArgument` (``plant``) if the engine's optional package is not
    installed (``"mujoco"`` needs the ``[mujoco]`` extra)."""
    if plant != "mujoco":
        return
    # A lazy import, on purpose: MuJoCo is an optional extra, and only this engine needs it.
    try:
        import mujoco  # noqa: F401
    except ModuleNotFoundError as error:
        if error.name != "mujoco":
            raise
        raise InvalidArgument(
            "plant",
            "an installed engine: for plant='mujoco' install the [mujoco] extra "
            '(pip install ".[mujoco]" in the checkout, or pip install mujoco)',
            "mujoco (not installed)",
        ) from error


def _mujoco_plant(scenario: Scenario, contact: Surface) -> Plant:
    require_engine("mujoco")
    from .mujoco import MujocoPlant

    return MujocoPlant(
        scenario.plant_model,
        contact,
        surface_friction=contact.friction,
        integrator=scenario.physics.integrator,
        substeps=scenario.physics.physics_substeps,
        torque_saturation=scenario.faults.torque_saturation,
        # A true robot given apart from the controller's (e.g. with a payload) has
        # inertias the URDF lacks: write them into MuJoCo's bodies (and check them).
        inertias="urdf" if scenario.physics.plant_robot is None else "model",
    )


def task_start_configuration(scenario: Scenario, tracker: Tracker) -> FloatArray:
    """Joint configuration at the first point of the contact path (nq,)."""
    guess = (
        scenario.robot.reference_posture
        if scenario.task.initial_guess is None
        else scenario.task.initial_guess
    )
    start = scenario.task.path.start
    if scenario.contact_detection is not None:
        start = start - scenario.contact_detection.start_clearance * scenario.task.known_normal
    return tracker.solve(np.asarray(guess, dtype=float), start, 0.0)


def check_normal_is_estimated(wrench: tuple[str, ...], normal: FloatArray) -> None:
    """The force loop (19) regulates ``n·ĥ``: the estimated forces must span ``n``."""
    axes = [i for i, name in enumerate(("fx", "fy", "fz")) if name in wrench]
    if float(np.linalg.norm(normal[axes])) < 1.0 - 1e-9:
        raise NotObservable(
            f"wrench: the estimated components {list(wrench)} do not contain the contact "
            f"normal {normal.tolist()}: the force loop would regulate a force it cannot see"
        )


def prepare(scenario: Scenario, ctrl: AdaptiveInteractionController) -> tuple[Tracker, FloatArray]:
    """Before a run: the controller reset to the scenario's first law; the tracker and the
    task's start configuration (nq,), where the estimated wrench must be observable (18)
    and contain the contact normal."""
    ctrl.reset()
    ctrl.phase = initial_phase(scenario)
    tracker = build_tracker(scenario)
    q_task = task_start_configuration(scenario, tracker)
    ctrl.check_observability(q_task)
    check_normal_is_estimated(ctrl.wrench, scenario.task.known_normal)
    return tracker, q_task
