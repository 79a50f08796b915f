"""What an arm's tip can do (:func:`arm_reach`): how many directions its joints move it
in, the plane a planar arm moves in, how far it reaches; from configurations sampled
inside the joint limits."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .._validation import FloatArray
from ..errors import InvalidArgument
from ..robot import Robot
from ..robot.model import limited_coordinates


@dataclass(frozen=True)
class ArmReach:
    """What an arm's tip can do, from random configurations inside the joint limits.

    Attributes:
        position_rank: Directions the joints move the tip in (1, 2 or 3).
        plane_axis: For a planar arm (rank 2), the world axis (0, 1, 2) normal to the plane
            the tip moves in; ``None`` for a spatial arm.
        base: The first joint's position in the world [m], shape (3,).
        reach: The farthest tip distance from ``base`` [m].
        configurations: The sampled configurations, shape (samples, nq).
        tips: Their tip positions [m], shape (samples, 3).
    """

    position_rank: int
    plane_axis: int | None
    base: FloatArray
    reach: float
    configurations: FloatArray
    tips: FloatArray

    def nearest(self, point: FloatArray) -> FloatArray:
        """The sampled configuration whose tip is nearest ``point`` (an IK start)."""
        return np.asarray(self.configurations[np.argmin(np.sum((self.tips - point) ** 2, 1))])


def arm_reach(robot: Robot, samples: int = 300, seed: int = 0) -> ArmReach:
    """Sample ``samples`` configurations (seeded) and measure the tip's reach and rank.

    Raises:
        InvalidArgument: A planar arm whose plane is not a world coordinate plane.
    """
    model, data = robot.model, robot.model.createData()
    rng = np.random.default_rng(seed)
    # A joint without limits (or with a URDF's empty 0..0 range) turns all the way round.
    limited = limited_coordinates(model)
    lower = np.where(limited, model.lowerPositionLimit, -np.pi)
    upper = np.where(limited, model.upperPositionLimit, np.pi)
    configurations, tips, rank = [], [], 0
    for _ in range(samples):
        q = _configuration(model, rng.uniform(lower, upper))
        configurations.append(q)
        J = pin.computeFrameJacobian(model, data, q, robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED)
        rank = max(rank, int(np.linalg.matrix_rank(J[:3], tol=1e-6)))
        tips.append(data.oMf[robot.tip_frame_id].translation.copy())
    base = data.oMi[1].translation.copy()
    spread = np.array(tips) - base
    reach = float(np.max(np.linalg.norm(spread, axis=1)))
    plane_axis = None
    if rank == 2:
        normal = np.linalg.svd(spread - spread.mean(axis=0))[2][2]
        plane_axis = int(np.argmax(np.abs(normal)))
        if abs(normal[plane_axis]) < 1.0 - 1e-6:
            raise InvalidArgument(
                "robot",
                "an arm whose tip moves in 3 directions, or a planar arm moving in a world "
                "coordinate plane (xy, xz or yz)",
                f"{robot.name}, whose tip moves in 2 directions only, not in such a plane (best"
                f" fit: normal {np.round(normal, 4).tolist()}: a tilted planar arm, or a "
                "2-joint arm such as a pan-tilt whose tip moves on a sphere)",
            )
    return ArmReach(rank, plane_axis, base, reach, np.array(configurations), np.array(tips))


def _configuration(model: pin.Model, angles: FloatArray) -> FloatArray:
    """A configuration from one coordinate per DOF (continuous joints: angle → cos, sin)."""
    q = pin.neutral(model)
    for j in range(1, model.njoints):
        joint = model.joints[j]
        value = angles[joint.idx_q]
        if joint.nq == 2 and joint.nv == 1:
            q[joint.idx_q : joint.idx_q + 2] = np.cos(value), np.sin(value)
        elif joint.nq == 1:
            q[joint.idx_q] = value
    return q
