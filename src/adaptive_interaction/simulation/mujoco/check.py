"""The build-time check: MuJoCo's arm is the Pinocchio model's arm.

At a few states (the neutral one at rest, then random ones within the joint limits),
MuJoCo's mass matrix (``mj_fullM``, which includes the armature), its bias forces
(``qfrc_bias``: Coriolis, centrifugal and gravity) and the tip position are compared with
Pinocchio's ``crba``, ``rnea(q, q̇, 0)`` and the tip frame's placement. Any entry off by
more than ``rtol`` times the largest entry of its quantity raises
:class:`~adaptive_interaction.errors.PlantMismatch` naming it (quantity, row, column, both
values, the state). On the shipped arms the worst relative error is ~2e-15.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np
import pinocchio as pin

from ..._validation import FloatArray
from ...errors import PlantMismatch
from ...robot import Robot

#: Absolute floor of the comparison (entries that are zero in both models).
ATOL = 1e-12


def check_states(model: pin.Model, count: int, seed: int) -> list[tuple[FloatArray, FloatArray]]:
    """``count`` states ``(q, q̇)``: the neutral one at rest, then random ones."""
    rng = np.random.default_rng(seed)
    lower = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -np.pi)
    upper = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, np.pi)
    lower, upper = np.maximum(lower, -np.pi), np.minimum(upper, np.pi)
    pin.seed(int(rng.integers(2**31)))
    states = [(pin.neutral(model), np.zeros(model.nv))]
    for _ in range(count - 1):
        q = pin.randomConfiguration(model, lower, upper)
        states.append((q, rng.normal(0.0, 1.0, model.nv)))
    return states


def _compare(name: str, mj: FloatArray, pn: FloatArray, rtol: float) -> float:
    """The worst error relative to ``max |pn|``; raises naming it if above ``rtol``."""
    largest = float(np.max(np.abs(pn)))
    error = np.abs(mj - pn)
    index = np.unravel_index(int(np.argmax(error)), error.shape)
    if float(error[index]) > rtol * largest + ATOL:
        where = ", ".join(str(int(i)) for i in index)
        raise PlantMismatch(
            f"{name}[{where}]: MuJoCo {mj[index]:.10g} vs Pinocchio {pn[index]:.10g} "
            f"(|error| {error[index]:.3g} > {rtol:g} · {largest:.3g})"
        )
    return float(error[index]) / max(largest, 1e-300)


def check_dynamics(
    robot: Robot,
    m: mujoco.MjModel,
    d: mujoco.MjData,
    set_state: Callable[[FloatArray, FloatArray], None],
    dof: np.ndarray,
    tip_site: int,
    rtol: float = 1e-9,
    count: int = 4,
    seed: int = 0,
) -> dict[str, float]:
    """Compare ``M(q)``, ``c(q, q̇) + g(q)`` and the tip position with Pinocchio's.

    Args:
        robot: The robot (its Pinocchio model is the reference).
        m: MuJoCo's compiled model of it.
        d: Its data (the state is overwritten).
        set_state: Writes a Pinocchio state ``(q, q̇)`` into ``d``.
        dof: MuJoCo's dof index of each Pinocchio velocity index, shape (nv,).
        tip_site: MuJoCo's site at the tip frame.
        rtol: Allowed error relative to the largest entry of each quantity.
        count: Number of states (the neutral one, then random ones).
        seed: Seed of the random states.

    Returns:
        The worst relative error of each quantity (``mass_matrix``, ``bias``, ``tip``).

    Raises:
        PlantMismatch: Naming the worst entry and the state.
    """
    model, data = robot.model, robot.model.createData()
    worst = {"mass_matrix": 0.0, "bias": 0.0, "tip": 0.0}
    full = np.zeros((m.nv, m.nv))
    for k, (q, v) in enumerate(check_states(model, count, seed)):
        set_state(q, v)
        mujoco.mj_forward(m, d)
        mujoco.mj_fullM(m, d, full)
        B = pin.crba(model, data, q)
        B = np.triu(B) + np.triu(B, 1).T
        bias = pin.rnea(model, data, q, v, np.zeros(model.nv))
        pin.framesForwardKinematics(model, data, q)
        tip = data.oMf[robot.tip_frame_id].translation
        try:
            for name, mj, pn in (
                ("mass_matrix", full[np.ix_(dof, dof)], B),
                ("bias", d.qfrc_bias[dof], bias),
                ("tip", d.site_xpos[tip_site], tip),
            ):
                worst[name] = max(worst[name], _compare(name, mj, pn, rtol))
        except PlantMismatch as error:
            state = f"{robot.name}, state {k} (q = {np.round(q, 4).tolist()})"
            raise PlantMismatch(f"MuJoCo plant of {state}: {error}") from None
    return worst
