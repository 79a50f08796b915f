"""The FR3's task for a live run: the robot's URDF, its hand, the table task sized to it.

:func:`franka_robot` loads a Franka's URDF with the tool frame at the hand's TCP and the
end effector's inertia the robot reports (``m_ee``, ``F_x_Cee``, ``I_ee``: the hand, as set
in Desk) added at the flange, so the controller's model is the one libfranka compensates
with. :func:`check_against_libfranka` compares it with libfranka's own model at connect
time. :func:`franka_task` is ``run --robot``'s table task on it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from .._validation import FloatArray
from ..control import ContactDetection
from ..errors import PlantMismatch
from ..reference.optimal_exciting import optimal_exciting_trajectory
from ..robot import Robot, load_robot
from ..scenarios.any_arm import arm_task
from ..scenarios.excitation_cache import OPTIMAL_HARMONICS
from ..scenarios.fast_identification import identification_first
from ..scenarios.task_sizing import task_gains
from ..simulation import Scenario
from .franka_sim import JointDynamics
from .loop import QUINTIC_PEAK

#: The Franka Hand's TCP in the flange frame [m] (libfranka's default ``F_T_NE``: between
#: the fingers, not where they touch a surface).
HAND_TCP = (0.0, 0.0, 0.1034)
#: The Franka Hand's fingertips in the flange frame [m]: the lowest point of the fingers'
#: collision meshes in franky-sim's model, 8.9 mm below the TCP; the point that touches a
#: table when the hand presses straight down (the default contact point).
FINGERTIPS = (0.0, 0.0, 0.1123)
#: The live task's start above the table [m], approach speed [m/s], and length [s] (the
#: tare, the approach, the path's 1.5 s rest and 3 s slide, then 2 s of hold).
START_CLEARANCE, APPROACH_SPEED, TASK_DURATION = 0.01, 0.01, 9.0
#: Where the FR3's identification motion is designed about [rad]: the middle of its
#: workspace, every joint at least 0.3 rad inside its limits (above a low table the arm is
#: folded near its limits and no motion about that pose meets them).
IDENTIFICATION_POSTURE = (0.0, -0.3, 0.0, -2.0, 0.0, 1.9, 0.785)
#: The identification motion's length [s], and the approach's peak joint speed after it
#: [rad/s].
IDENTIFICATION_DURATION, APPROACH_JOINT_SPEED = 15.0, 0.5
#: How far our model may be from libfranka's at connect time, per quantity, as a fraction
#: of that quantity's largest entry (a real robot's model is not its URDF: a few % apart).
MODEL_TOLERANCE = 0.05


@dataclass(frozen=True)
class EndEffector:
    """The end effector's inertia the robot reports, at the flange.

    Attributes:
        mass: [kg].
        center: Centre of mass in the flange frame [m] (3,).
        inertia: Rotational inertia about the centre of mass [kg m²] (3, 3).
    """

    mass: float
    center: FloatArray
    inertia: FloatArray

    @classmethod
    def of_state(cls, state: Any) -> EndEffector:
        """From a libfranka ``RobotState``: the total the robot's model compensates, the
        end effector and any load set on it (``m_total``, ``F_x_Ctotal``, column-major
        ``I_total``)."""
        return cls(
            float(state.m_total),
            np.array(state.F_x_Ctotal, dtype=float),
            np.array(state.I_total, dtype=float).reshape(3, 3, order="F"),
        )


def franka_robot(
    urdf: str | Path,
    end_effector: EndEffector | None = None,
    flange: str | None = None,
    tcp: tuple[float, float, float] = FINGERTIPS,
    joints: JointDynamics | None = None,
) -> Robot:
    """A Franka's model for the controller.

    Args:
        urdf: The robot's URDF (7 joints).
        end_effector: Added at the flange (the hand); ``None``: nothing added.
        flange: The flange frame; default the frame whose name ends with ``link8``.
        tcp: The contact point in the flange frame [m] (the contact frame).
        joints: The joints' dry friction (the stiction bound, the controller's friction
            model), damping and rotor inertia (the gains are sized on it); default the
            URDF's.
    """
    robot = load_robot(urdf)
    if flange is None:
        flange = next(name for name in robot.frame_names if name.endswith("link8"))
    robot = robot.with_tip_frame(flange)
    if end_effector is not None and end_effector.mass > 0.0:
        robot = robot.with_payload(end_effector.mass, end_effector.center, end_effector.inertia)
    if joints is not None:
        robot.model.friction[:] = joints.friction
        robot.model.damping[:] = joints.damping
        robot.model.armature[:] = joints.armature
    return load_robot_tool(robot, tcp)


def load_robot_tool(robot: Robot, tcp: tuple[float, float, float]) -> Robot:
    """``robot`` with the contact frame ``<flange>_tcp`` at ``tcp`` in its tip frame."""
    model = robot.model
    parent = model.frames[robot.tip_frame_id]
    name = f"{robot.tip_frame}_tcp"
    if not model.existFrame(name):
        model.addFrame(
            pin.Frame(
                name,
                parent.parentJoint,
                robot.tip_frame_id,
                parent.placement * pin.SE3(np.eye(3), np.asarray(tcp, dtype=float)),
                pin.FrameType.OP_FRAME,
            )
        )
    return robot.with_tip_frame(name)


def franka_task(
    robot: Robot, desired_force: float, stiffness: float, duration: float = TASK_DURATION
) -> Scenario:
    """The table task for the Franka (``run --robot``'s, :func:`~adaptive_interaction.
    scenarios.any_arm.arm_task`): press ``desired_force`` [N] on a table of stiffness about
    ``stiffness`` [N/m] below the tool, slide, hold; ``duration`` [s] from the task's start.

    The task starts :data:`START_CLEARANCE` above the table and detects the contact
    (:class:`~adaptive_interaction.control.ContactDetection`): it holds still while ``ĥ``
    settles and tares it (what the model does not know of the arm, such as the fingers
    the robot's own gravity model leaves out, is read as a force until tared: 0.23 N on
    the simulated FR3, 4.6 % of a 5 N set point), approaches at :data:`APPROACH_SPEED`,
    and switches to the contact law on touch.

    The task's place is sized on the arm without its rotor inertia and viscous friction,
    the gains on the whole model: with the rotors the sizing picks a table at 0.71 m reached
    stretched out, whose first cycles saturate joint 2; without them, the gains of joint 7
    (the flange's spin) are sized for the hand's inertia alone, 35 times too soft, and it
    stick-slips on its dry friction."""
    bare = robot.model.copy()
    bare.armature[:] = 0.0
    bare.damping[:] = 0.0
    task = arm_task(
        dataclasses.replace(robot, model=bare),
        f"{robot.name}-live",
        desired_force,
        stiffness,
        duration,
    )
    assert task.task.initial_guess is not None
    gains = task_gains(
        robot, task.task.initial_guess, 1.0 / task.dt, task.estimation.wrench, stiffness
    )
    detection = ContactDetection.for_force(
        desired_force, start_clearance=START_CLEARANCE, approach_speed=APPROACH_SPEED
    )
    return task.replace(robot=robot, gains=gains, contact_detection=detection)


def check_against_libfranka(
    robot: Robot,
    q: FloatArray,
    mass: FloatArray,
    gravity: FloatArray,
    jacobian: FloatArray,
    tolerance: float = MODEL_TOLERANCE,
) -> None:
    """Raise :class:`~adaptive_interaction.errors.PlantMismatch` naming the worst entry if
    the model's mass matrix (without armature: libfranka's has none), gravity or linear tip
    Jacobian at ``q`` differs from libfranka's by more than ``tolerance`` of the largest
    entry."""
    model = robot.model.copy()
    model.armature[:] = 0.0
    data = model.createData()
    ours_mass = pin.crba(model, data, q)
    ours_mass = np.triu(ours_mass) + np.triu(ours_mass, 1).T
    ours_gravity = pin.computeGeneralizedGravity(model, data, q)
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    ours_jacobian = pin.getFrameJacobian(model, data, robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED)
    for name, ours, theirs in (
        ("mass matrix", ours_mass, np.asarray(mass)),
        ("gravity", ours_gravity, np.asarray(gravity)),
        ("tip Jacobian (linear)", ours_jacobian[:3], np.asarray(jacobian)[:3]),
    ):
        error = np.abs(ours - theirs)
        scale = max(float(np.abs(theirs).max()), 1e-9)
        if error.max() > tolerance * scale:
            index = np.unravel_index(int(error.argmax()), error.shape)
            raise PlantMismatch(
                f"robot: the URDF's {name} differs from libfranka's at q = "
                f"{np.round(q, 3).tolist()}: entry {tuple(int(i) for i in index)} is "
                f"{ours[index]:.4g} against libfranka's {theirs[index]:.4g} (more than "
                f"{tolerance:.0%} of the largest, {scale:.4g}): wrong URDF, end effector or TCP?"
            )


def identified_first(task: Scenario, seed: int = 0) -> Scenario:
    """``task`` with 15 s of identification first (:func:`~adaptive_interaction.scenarios.
    fast_identification.identification_first`), the motion designed about
    :data:`IDENTIFICATION_POSTURE` (:func:`~adaptive_interaction.reference.
    optimal_exciting_trajectory`: a minute or two), the approach to the task timed for a
    peak joint speed of :data:`APPROACH_JOINT_SPEED`."""
    surface = (
        np.asarray(task.task.contact.point, dtype=float),
        np.asarray(task.task.contact.normal),
    )
    motion, _ = optimal_exciting_trajectory(
        task.robot,
        np.array(IDENTIFICATION_POSTURE),
        IDENTIFICATION_DURATION,
        harmonics=OPTIMAL_HARMONICS,
        base_frequency=4.0 * np.pi / IDENTIFICATION_DURATION,
        surface=surface,
        seed=seed,
    )
    assert task.task.initial_guess is not None
    distance = float(np.max(np.abs(motion.final_posture - task.task.initial_guess)))
    # Two quintic moves (through the pre-contact pose) share the approach's duration.
    approach = max(3.0, 2.0 * QUINTIC_PEAK * distance / APPROACH_JOINT_SPEED)
    return identification_first(task, motion=motion).replace(approach_duration=approach)
