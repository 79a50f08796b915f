"""The contact environment: an elastic, unilateral plane (eqs. 5–6), optionally frictional.

While the tip is inside the surface (``n·(x − x0) > 0``), the robot exerts on the
environment the wrench ``h = [K (x − x0); 0]`` with ``K = k n nᵀ`` (eq. 6); outside it,
``h = 0``. ``n`` is the unit normal pointing *into* the surface and ``x0`` a point of the
undeformed surface, so the normal force ``n·h = k · penetration`` is positive when pressing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from .._validation import FloatArray, positive_scalar, unit_vector, vector
from ..errors import InvalidArgument, NonFiniteValue


@dataclass(frozen=True)
class ContactPlane:
    """A flat elastic surface, optionally with Coulomb friction.

    Attributes:
        normal: Unit normal pointing into the surface, shape (3,), world frame.
        point: A point ``x0`` of the undeformed surface, shape (3,) [m].
        stiffness: Normal stiffness ``k`` [N/m], > 0.
        friction: Coulomb coefficient ``μ`` >= 0 (0: frictionless, the paper's eq. 6).
        slip_velocity: Regularisation ``ε`` of the friction law [m/s], > 0: the tangential
            force is ``μ f_n v_t / √(‖v_t‖² + ε²)`` (a smooth Coulomb law, so the built-in
            plant stays an ODE; a sticking tip creeps at about ``ε ‖f_t‖ / (μ f_n)``).
    """

    normal: FloatArray
    point: FloatArray
    stiffness: float
    friction: float = 0.0
    slip_velocity: float = 1e-3
    _plane: tuple[float, ...] = field(init=False, repr=False, compare=False)

    def __init__(
        self,
        normal: ArrayLike,
        point: ArrayLike,
        stiffness: float,
        friction: float = 0.0,
        slip_velocity: float = 1e-3,
    ) -> None:
        object.__setattr__(self, "normal", unit_vector("normal", normal))
        object.__setattr__(self, "point", vector("point", point, 3).copy())
        object.__setattr__(self, "stiffness", positive_scalar("stiffness", stiffness))
        object.__setattr__(self, "friction", positive_scalar("friction", friction, allow_zero=True))
        object.__setattr__(self, "slip_velocity", positive_scalar("slip_velocity", slip_velocity))
        self.normal.flags.writeable = False
        self.point.flags.writeable = False
        # Python floats for the depth: indexing NumPy arrays costs ~0.1 µs an entry.
        object.__setattr__(self, "_plane", (*self.normal.tolist(), *self.point.tolist()))

    def penetration(self, x: FloatArray) -> float:
        """Signed depth ``n·(x − x0)`` of point ``x`` [m]: > 0 inside the surface."""
        n0, n1, n2, p0, p1, p2 = self._plane
        values = x.tolist() if isinstance(x, np.ndarray) else x
        x0, x1, x2 = values[0], values[1], values[2]
        return float(n0 * (x0 - p0) + n1 * (x1 - p1) + n2 * (x2 - p2))

    def wrench(
        self, x: FloatArray, out: FloatArray | None = None, velocity: FloatArray | None = None
    ) -> FloatArray:
        """Wrench ``h`` the robot exerts at the tip ``x`` (eqs. 5–6), shape (6,) [N, N m].

        With friction and the tip ``velocity`` (3,) [m/s], the tangential part is the
        friction the sliding tip drags the surface with (along the tangential velocity:
        the surface's reaction on the robot opposes the motion).
        """
        out = np.zeros(6) if out is None else out
        if len(x) != 3:
            raise InvalidArgument("x", "a 3-vector [m]", f"length {len(x)}")
        depth = self.penetration(x)
        if not math.isfinite(depth):
            raise NonFiniteValue("x", "a finite position", f"{x}")
        if depth > 0.0:
            normal_force = self.stiffness * depth
            np.multiply(self.normal, normal_force, out=out[:3])
            if self.friction > 0.0 and velocity is not None:
                n = self.normal
                tangential = velocity - float(n @ velocity) * n
                speed = math.sqrt(float(tangential @ tangential) + self.slip_velocity**2)
                out[:3] += (self.friction * normal_force / speed) * tangential
        else:
            out[:3] = 0.0
        out[3:] = 0.0
        return out

    def equilibrium_depth(self, force: float) -> float:
        """Penetration at which the normal force equals ``force`` [m]: ``force / k``."""
        return positive_scalar("force", force, allow_zero=True) / self.stiffness
