"""The FR3's task for a live run: the robot's URDF, its hand, the table task sized to it.

:func:`franka_robot` loads a Franka's URDF with the tool frame at the hand's TCP and the
end effector's inertia the robot reports (``m_ee``, ``F_x_Cee``, ``I_ee``: the hand, as set
in Desk) added at the flange, so the controller's model is the one libfranka compensates
with. :func:`check_against_libfranka` compares it with libfranka's own model at connect
time. :func:`franka_task` is ``run --robot``'s table task on it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from .._validation import FloatArray
from ..errors import PlantMismatch
from ..robot import Robot, load_robot
from ..scenarios.any_arm import arm_task
from ..simulation import Scenario

#: The Franka Hand's TCP in the flange frame [m] (libfranka's default ``F_T_NE``: between
#: the fingers, not where they touch a surface).
HAND_TCP = (0.0, 0.0, 0.1034)
#: The Franka Hand's fingertips in the flange frame [m]: the lowest point of the fingers'
#: collision meshes in franky-sim's model, 8.9 mm below the TCP; the point that touches a
#: table when the hand presses straight down (the default contact point).
FINGERTIPS = (0.0, 0.0, 0.1123)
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
        """From a libfranka ``RobotState`` (``m_ee``, ``F_x_Cee``, column-major ``I_ee``)."""
        return cls(
            float(state.m_ee),
            np.array(state.F_x_Cee, dtype=float),
            np.array(state.I_ee, dtype=float).reshape(3, 3, order="F"),
        )


def franka_robot(
    urdf: str | Path,
    end_effector: EndEffector | None = None,
    flange: str | None = None,
    tcp: tuple[float, float, float] = FINGERTIPS,
    joint_friction: FloatArray | None = None,
) -> Robot:
    """A Franka's model for the controller.

    Args:
        urdf: The robot's URDF (7 joints).
        end_effector: Added at the flange (the hand); ``None``: nothing added.
        flange: The flange frame; default the frame whose name ends with ``link8``.
        tcp: The contact point in the flange frame [m] (the contact frame).
        joint_friction: Coulomb (dry) friction per joint [N m] (7,), for the stiction bound
            and the controller's friction model; default the URDF's.
    """
    robot = load_robot(urdf)
    if flange is None:
        flange = next(name for name in robot.frame_names if name.endswith("link8"))
    robot = robot.with_tip_frame(flange)
    if end_effector is not None and end_effector.mass > 0.0:
        robot = robot.with_payload(end_effector.mass, end_effector.center, end_effector.inertia)
    if joint_friction is not None:
        robot.model.friction[:] = joint_friction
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
    robot: Robot, desired_force: float, stiffness: float, duration: float | None = None
) -> Scenario:
    """The table task for the Franka (``run --robot``'s, :func:`~adaptive_interaction.
    scenarios.any_arm.arm_task`): press ``desired_force`` [N] on a table of stiffness about
    ``stiffness`` [N/m] below the tool, slide, hold."""
    return arm_task(robot, f"{robot.name}-live", desired_force, stiffness, duration)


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
