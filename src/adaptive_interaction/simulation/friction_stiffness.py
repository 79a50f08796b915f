"""How stiff a robot's joint friction is for an explicit integrator, and what integrates it.

URDF ``damping`` ``F`` (and the slope ``F_c / v_c`` of a smooth Coulomb law at rest) makes
the velocity decay at rates up to ``λ_max(B(q)⁻¹ F)`` [1/s]. RK4 integrates such a mode
stably with the step ``h`` only while ``λ h <= 2.785`` (its stability interval on the
negative real axis): a light wrist with ordinary URDF damping is beyond it at 1 kHz.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from .._validation import FloatArray
from ..control.gains import mass_matrix
from ..errors import ModelError, StiffPlant
from ..robot import Robot

#: RK4's stability interval on the negative real axis: a mode decaying at ``λ`` [1/s] is
#: integrated stably with the step ``h`` only while ``λ h <= 2.785``.
RK4_STABLE_STEP = 2.785
#: The most RK4 substeps :func:`accurate_integrator` takes before it keeps semi-implicit
#: Euler (stable for any friction, but first-order: it biases a batch fit).
MAX_RK4_SUBSTEPS = 16
#: Velocity scale of the built-in plant's smooth Coulomb law ``F_c tanh(q̇ / v_c)`` [rad/s].
COULOMB_VELOCITY = 0.01


def friction_rate(
    robot: Robot, q: FloatArray, coulomb_velocity: float | None = None
) -> tuple[float, int]:
    """``λ_max(B(q)⁻¹ F)`` [1/s], the fastest decay the viscous friction ``F`` (the URDF's
    ``damping``) imposes at ``q``, and the velocity index of the joint its mode moves most.
    With ``coulomb_velocity`` [rad/s], ``F`` also holds the slope ``F_c / v_c`` of the
    smooth Coulomb law at rest (the stiffest it gets).

    Raises:
        ModelError: ``B`` is singular (a joint moving no mass, named).
    """
    damping = np.asarray(robot.model.damping, dtype=float)
    if coulomb_velocity is not None:
        damping = damping + np.asarray(robot.model.friction, dtype=float) / coulomb_velocity
    if not np.any(damping > 0):
        return 0.0, 0
    scale = np.sqrt(np.maximum(damping, 0.0))
    inverse = np.linalg.inv(mass_matrix(robot, q))
    eigenvalues, vectors = np.linalg.eigh(scale[:, None] * inverse * scale)
    return float(eigenvalues[-1]), int(np.argmax(np.abs(vectors[:, -1])))


def accurate_integrator(robot: Robot, q: FloatArray, dt: float) -> tuple[str, int] | None:
    """``("rk4", substeps)`` that integrate ``robot``'s friction at ``q`` stably at the
    period ``dt`` [s] (its viscous and its smooth Coulomb law at rest: 90 % of RK4's
    interval), or ``None`` where that takes more than :data:`MAX_RK4_SUBSTEPS`.

    A batch fit of the simulated motion needs the plant to follow the model's continuous
    dynamics: on a Kinova with an unknown 0.3 kg, semi-implicit Euler at 4 substeps left
    the fit 3.7 times better than the URDF (16 substeps: 15 times), RK4 at one step 2.4e5.
    """
    try:
        rate, _ = friction_rate(robot, q, COULOMB_VELOCITY)
    except (ModelError, np.linalg.LinAlgError):
        return None
    substeps = max(1, math.ceil(rate * dt / (0.9 * RK4_STABLE_STEP)))
    return ("rk4", substeps) if substeps <= MAX_RK4_SUBSTEPS else None


def warn_if_stiff(robot: Robot, q: FloatArray, dt: float, substeps: int, integrator: str) -> None:
    """:class:`StiffPlant` when RK4's step ``dt / substeps`` is beyond its stability
    interval for the URDF's friction at ``q`` (nothing for the implicit integrator, which
    is stable whatever the friction, or where ``B`` is singular: the step names that)."""
    if integrator != "rk4":
        return
    try:
        rate, index = friction_rate(robot, q)
    except (ModelError, np.linalg.LinAlgError):
        return
    h = dt / substeps
    if rate * h <= RK4_STABLE_STEP:
        return
    joint = robot.joint_names[index] if index < len(robot.joint_names) else str(index)
    unit = "N s/m" if robot.prismatic[index] else "N m s/rad"
    warnings.warn(
        f"plant: the viscous friction of {robot.name}'s joint {joint!r} "
        f"({robot.model.damping[index]:g} {unit}) is too stiff for RK4 at a step of {h:g} s: "
        f"λ_max(B⁻¹ F) h = {rate * h:.3g} > {RK4_STABLE_STEP} and the simulation diverges; "
        f"integrator='implicit-euler' is stable for any friction, or substeps >= "
        f"{math.ceil(rate * dt / (0.9 * RK4_STABLE_STEP))}",
        StiffPlant,
        stacklevel=3,
    )
