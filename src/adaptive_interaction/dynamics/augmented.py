"""The augmented regressor ``Y_a = [Y, Jᵀ Sᵀ]`` of eq. (4), for analysis and tests.

``Y_a [π; S h]`` is the torque of eq. (3); ``J`` is the tip frame's world-aligned Jacobian
(``pin.LOCAL_WORLD_ALIGNED``) and ``S`` selects the estimated wrench components. The
controller builds the same rows, transposed, into its own buffers at each step.
"""

from __future__ import annotations

import numpy as np

from .._validation import FloatArray
from .regressor import Regressor
from .wrench import WrenchJacobian, WrenchSelection


def augmented_regressor(
    regressor: Regressor,
    q: FloatArray,
    dq: FloatArray,
    dq_r: FloatArray,
    ddq_r: FloatArray,
    wrench: tuple[str, ...] | None = None,
) -> FloatArray:
    """``Y_a = [Y, Jᵀ Sᵀ]`` (eq. 4), shape (nv, n_params + r).

    Args:
        regressor: The robot's regressor (full or base columns).
        q, dq, dq_r, ddq_r: The state and reference of :meth:`Regressor.__call__`.
        wrench: The components ``S`` selects (default: the robot's).
    """
    robot = regressor.robot
    selection = WrenchSelection(robot.wrench if wrench is None else wrench)
    JS = WrenchJacobian(robot.model, robot.tip_frame_id, selection)(q)  # (checks q)
    return np.hstack([regressor(q, dq, dq_r, ddq_r), JS.T])
