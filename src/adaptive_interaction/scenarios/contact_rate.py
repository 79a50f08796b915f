"""Whether a control rate resolves the tip's contact with a surface.

On a surface of stiffness ``k`` the tip is a mass–spring of natural frequency
``ω_c = √(k / m_n)``, with ``m_n = 1 / (nᵀ J B⁻¹ Jᵀ n)`` the arm's effective mass along
the surface normal ``n`` at ``q`` (``B`` the mass matrix, ``J`` the tip's translation
Jacobian). A loop whose period ``dt`` is not small against ``1/ω_c`` samples the contact
too coarsely for its torque, held through each period, to act on it: on a 0.04 kg effective
mass pressing a 1e7 N/m surface at 8 kHz (``ω_c dt = 2``) the force settled 37 % off its set
point, and at 1e9 N/m it reached 1e5 times it. Measured on the same light arm, the task held
to 3e-5 at ``ω_c dt = 0.53–0.61``; so :func:`arm_task <.any_arm.arm_task>` asks for
``ω_c dt ≤`` :data:`CONTACT_RESOLUTION`.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from .._validation import FloatArray
from ..control.gains import CONTACT_RESOLUTION, mass_matrix
from ..robot import Robot

__all__ = ["CONTACT_RESOLUTION", "contact_frequency", "resolves_contact"]


def contact_frequency(robot: Robot, q: FloatArray, normal: FloatArray, stiffness: float) -> float:
    """``ω_c = √(k nᵀ J B⁻¹ Jᵀ n)`` [rad/s] of the tip at ``q`` pressing along ``normal``
    (3,) a surface of ``stiffness`` [N/m].

    Raises:
        ModelError: ``B(q)`` is singular (a joint moves no mass; it names the joint).
    """
    data = robot.model.createData()
    J = pin.computeFrameJacobian(robot.model, data, q, robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED)[
        :3
    ]
    direction = J.T @ np.asarray(normal, dtype=float)
    mobility = float(direction @ np.linalg.solve(mass_matrix(robot, q), direction))
    return math.sqrt(stiffness * max(mobility, 0.0))


def resolves_contact(
    robot: Robot, q: FloatArray, normal: FloatArray, stiffness: float, control_rate: float
) -> bool:
    """Whether a loop at ``control_rate`` [Hz] resolves the contact at ``q``:
    ``ω_c / control_rate ≤`` :data:`CONTACT_RESOLUTION`."""
    return contact_frequency(robot, q, normal, stiffness) <= CONTACT_RESOLUTION * control_rate
