"""The stiction ambiguity of a sensorless wrench estimate.

A joint at rest holds any friction torque in ``[−F_c, F_c]`` (dry friction, stiction), and
nothing a controller measures tells that torque from a contact force: both are a torque
at the joints that no motion reveals. The estimate of the augmented law absorbs it through
``Jᵀ Sᵀ ĥ`` (eqs. 3–4), so ``ĥ`` is known only up to the image of the friction box
under the least-squares map ``P = (S J Jᵀ Sᵀ)⁻¹ S J`` (r × nv, [1/m] or [1/rad]):

    |ĥ_i − h_i| ≤ Σ_j |P_ij| a_j,   a_j = F_c,j (1 − tanh(|q̇_j| / v_c))  [N m]

``a_j`` is the friction a joint can hide: all of ``F_c`` at rest, none once it slides (the
friction then has the sign of the velocity and the model's Coulomb term accounts for it).
The bound holds for any plant whose friction at rest lies in ``±F_c``: the built-in
smooth law and MuJoCo's dry ``frictionloss`` alike.
"""

from __future__ import annotations

import numpy as np

from .._validation import FloatArray


def stiction_bound(
    wrench_jacobian: FloatArray,
    coulomb_friction: FloatArray,
    velocity: FloatArray,
    coulomb_velocity: float | FloatArray,
) -> FloatArray:
    """The bound on ``|ĥ − h|`` per estimated component from joint stiction.

    Args:
        wrench_jacobian: ``S J`` at the current configuration, shape (r, nv).
        coulomb_friction: ``F_c`` per joint, shape (nv,) [N m], >= 0.
        velocity: Measured joint velocity ``q̇``, shape (nv,) [rad/s].
        coulomb_velocity: ``v_c``, the velocity over which friction takes its sign [rad/s]
            (a float, or one per joint (nv,)).

    Returns:
        The bound, shape (r,) [N, N m] (``inf`` where ``S J`` loses rank).
    """
    hidden = coulomb_friction * (1.0 - np.tanh(np.abs(velocity) / coulomb_velocity))
    try:
        projection = np.linalg.solve(wrench_jacobian @ wrench_jacobian.T, wrench_jacobian)
    except np.linalg.LinAlgError:
        return np.full(wrench_jacobian.shape[0], np.inf)
    return np.abs(projection) @ hidden


def stiction_bounds(
    wrench_jacobians: FloatArray,
    coulomb_friction: FloatArray,
    velocities: FloatArray,
    coulomb_velocity: float | FloatArray,
) -> FloatArray:
    """:func:`stiction_bound` of ``N`` steps at once: ``wrench_jacobians`` (N, r, nv),
    ``coulomb_friction`` and ``velocities`` (N, nv); returns (N, r), the same products and
    solves as step by step (and step by step, ``inf`` at that step, if one ``S J`` loses
    rank)."""
    hidden = coulomb_friction * (1.0 - np.tanh(np.abs(velocities) / coulomb_velocity))
    gram = wrench_jacobians @ wrench_jacobians.transpose(0, 2, 1)
    try:
        projection = np.linalg.solve(gram, wrench_jacobians)
    except np.linalg.LinAlgError:
        return np.array(
            [
                stiction_bound(J, f, v, coulomb_velocity)
                for J, f, v in zip(wrench_jacobians, coulomb_friction, velocities, strict=True)
            ]
        )
    return (np.abs(projection) @ hidden[:, :, None])[:, :, 0]
