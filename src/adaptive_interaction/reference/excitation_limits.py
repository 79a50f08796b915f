"""The bounds an exciting motion keeps at every instant (:class:`ExcitationLimits`): the
joints' ranges less a margin, their speed, acceleration and torque, and the tip's clearance
from a surface; a motion's margins to each (:func:`limit_margins`), and the bound a posture
itself breaks, by name (:func:`tightest_bound`)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import FloatArray, positive_scalar, vector
from ..errors import InvalidArgument
from ..robot import Robot
from ..robot.model import limited_coordinates
from .exciting import ExcitingTrajectory

#: One sample ``(q, q̇, q̈)`` of a motion.
State = tuple[FloatArray, FloatArray, FloatArray]
#: The largest position margin, as a fraction of the joint's range.
MARGIN_OF_RANGE = 0.2


@dataclass(frozen=True)
class ExcitationLimits:
    """Bounds an exciting motion must respect at every instant.

    Each bound is in the joint's own unit: a revolute joint's in [rad], a prismatic
    joint's in [m] (the ``prismatic_*`` fields: 0.1 rad of margin is 57 mm at half a metre,
    so a slide gets 1 cm; its speed and acceleration caps are a light linear axis's).
    A margin larger than a fifth of the joint's range is cut to that, so that a short
    joint keeps room to move.

    Attributes:
        position_margin: Clearance from each revolute joint's position limits [rad].
        velocity_fraction: ``|q̇_j| <= fraction · velocityLimit_j`` (the URDF's; a limit of
            0, a URDF without one, leaves the cap alone).
        velocity_cap: ... and ``<= velocity_cap`` [rad/s] (URDFs list motor maxima).
        acceleration: ``|q̈_j| <= acceleration`` [rad/s²].
        torque_fraction: ``|τ_j| <= fraction · effortLimit_j`` (inverse dynamics).
        clearance: Smallest distance of the tip from the surface [m] (when one is given).
        prismatic_margin: Clearance from a prismatic joint's limits [m].
        prismatic_velocity_cap: A prismatic joint's speed cap [m/s].
        prismatic_acceleration: A prismatic joint's acceleration bound [m/s²].
    """

    position_margin: float = 0.1
    velocity_fraction: float = 0.9
    velocity_cap: float = 2.0
    acceleration: float = 8.0
    torque_fraction: float = 0.8
    clearance: float = 0.03
    prismatic_margin: float = 0.01
    prismatic_velocity_cap: float = 0.5
    prismatic_acceleration: float = 2.0

    def __post_init__(self) -> None:
        for name, value in dataclasses.asdict(self).items():
            if name == "torque_fraction" or name == "velocity_fraction":
                if not (isinstance(value, (int, float)) and 0.0 < value <= 1.0):
                    raise InvalidArgument(name, "a fraction in (0, 1]", value)
            else:
                positive_scalar(name, value)

    def per_joint(self, robot: Robot) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(margin, velocity cap, acceleration)`` of each velocity coordinate, shapes
        (nv,) each, in its unit ([rad], [rad/s], [rad/s²] or [m], [m/s], [m/s²])."""
        linear = robot.prismatic
        margin = np.where(linear, self.prismatic_margin, self.position_margin)
        model = robot.model
        for i, v in _limited_pairs(model):
            span = model.upperPositionLimit[i] - model.lowerPositionLimit[i]
            margin[v] = min(margin[v], MARGIN_OF_RANGE * span)
        velocity = np.where(linear, self.prismatic_velocity_cap, self.velocity_cap)
        acceleration = np.where(linear, self.prismatic_acceleration, self.acceleration)
        return margin, velocity, acceleration


def sampled_states(trajectory: ExcitingTrajectory, count: int) -> list[State]:
    """``(q, q̇, q̈)`` at ``count`` interior instants, evenly spaced."""
    times = np.linspace(0.0, trajectory.duration, count + 2)[1:-1]
    return list(zip(*trajectory.samples(times), strict=True))


def _limited_pairs(model: pin.Model) -> list[tuple[int, int]]:
    """``(idx_q, idx_v)`` of each one-coordinate joint with a position limit (a finite,
    non-empty range: a URDF's 0..0 is none, :func:`~adaptive_interaction.robot.model.
    limited_coordinates`)."""
    limited = limited_coordinates(model)
    return [
        (joint.idx_q, joint.idx_v)
        for joint in model.joints[1:]
        if joint.nq == 1 and limited[joint.idx_q]
    ]


def limit_margins(
    robot: Robot,
    trajectory: ExcitingTrajectory,
    limits: ExcitationLimits,
    surface: tuple[ArrayLike, ArrayLike] | None = None,
    samples: int = 400,
) -> dict[str, FloatArray]:
    """Normalised margins of a motion to each bound (>= 0: inside), worst over samples.

    Keys: ``"position"``, ``"velocity"``, ``"acceleration"``, ``"torque"`` (per DOF,
    shape (nv,), e.g. ``1 − max|q̇_j| / bound_j``; position: distance to the nearer limit
    less the margin, over the margin) and ``"clearance"`` (shape (1,): tip distance from
    ``surface = (point, normal)`` (normal into the surface) less the clearance, over it).
    """
    return margins_at(robot, sampled_states(trajectory, samples), limits, surface)


def margins_at(
    robot: Robot,
    states: list[State],
    limits: ExcitationLimits,
    surface: tuple[ArrayLike, ArrayLike] | None,
) -> dict[str, FloatArray]:
    """:func:`limit_margins` at the sampled ``states``."""
    model, data = robot.model, robot.model.createData()
    q = np.array([s[0] for s in states])
    dq = np.abs(np.array([s[1] for s in states]))
    ddq_all = np.array([s[2] for s in states])
    margin, velocity_cap, acceleration = limits.per_joint(robot)
    urdf_speed = np.asarray(model.velocityLimit, dtype=float)  # (0: a URDF without one)
    speed = np.where(urdf_speed > 0, limits.velocity_fraction * urdf_speed, np.inf)
    velocity = np.minimum(speed, velocity_cap)
    effort = limits.torque_fraction * np.asarray(model.effortLimit)
    torque = np.abs(
        np.array([pin.rnea(model, data, s[0], s[1], s[2]) for s in states])
        + model.armature * ddq_all
        + model.damping * np.array([s[1] for s in states])
    )
    position = np.ones(model.nv)
    for i, v in _limited_pairs(model):
        gap = np.minimum(
            q[:, i] - model.lowerPositionLimit[i], model.upperPositionLimit[i] - q[:, i]
        )
        position[v] = (gap.min() - margin[v]) / margin[v]
    out = {
        "position": position,
        "velocity": 1.0 - dq.max(axis=0) / velocity,
        "acceleration": 1.0 - np.abs(ddq_all).max(axis=0) / acceleration,
        "torque": 1.0 - torque.max(axis=0) / np.where(effort > 0, effort, np.inf),
        "clearance": np.ones(1),
    }
    if surface is not None:
        point, normal = vector("point", surface[0], 3), vector("normal", surface[1], 3)
        heights = []
        for state in states:
            pin.forwardKinematics(model, data, state[0])
            pin.updateFramePlacement(model, data, robot.tip_frame_id)
            heights.append(-float(normal @ (data.oMf[robot.tip_frame_id].translation - point)))
        out["clearance"] = np.array([(min(heights) - limits.clearance) / limits.clearance])
    return out


def tightest_bound(
    robot: Robot, q0: FloatArray, at_rest: dict[str, FloatArray], limits: ExcitationLimits
) -> tuple[str, str]:
    """``(expected, got)`` of the refusal: the bound the posture itself breaks, by name."""
    key = min(at_rest, key=lambda k: float(np.min(at_rest[k])))
    v = int(np.argmin(at_rest[key]))
    name = robot.joint_names[v] if key != "clearance" else ""
    unit = "m" if key != "clearance" and robot.prismatic[v] else "rad"
    expected = "bounds some small motion about the posture meets"
    limited = {w: i for i, w in _limited_pairs(robot.model)}
    if key == "position" and v in limited:
        margin = limits.per_joint(robot)[0][v]
        model = robot.model
        i = limited[v]
        return expected, (
            f"joint {name!r} at {q0[i]:.4g} {unit}, within its margin {margin:.3g} {unit} of "
            f"its limits [{model.lowerPositionLimit[i]:.4g}, {model.upperPositionLimit[i]:.4g}]"
            f" {unit}: move the posture, or lower the margin"
        )
    if key == "torque":
        effort = robot.model.effortLimit[v]
        force = "N" if unit == "m" else "N m"
        return expected, (
            f"joint {name!r} needs over {limits.torque_fraction:.0%} of its effort limit "
            f"{effort:.4g} {force} to hold the posture"
        )
    if key == "clearance":
        return expected, f"the tip within {limits.clearance:g} m of the surface at the posture"
    return expected, f"joint {name!r}'s {key} bound is broken at rest ({at_rest[key][v]:.3g})"
