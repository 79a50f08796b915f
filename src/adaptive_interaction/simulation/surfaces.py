"""The contact environment: the :class:`Surface` protocol and the elastic plane (eqs. 5–6).

While the tip is inside the surface (``n·(x − x0) > 0``), the robot exerts on the
environment the wrench ``h = [K (x − x0); 0]`` with ``K = k n nᵀ`` (eq. 6); outside it,
``h = 0``. ``n`` is the unit normal pointing *into* the surface and ``x0`` a point of the
undeformed surface, so the normal force ``n·h = k · penetration`` is positive when pressing.

Curved surfaces (:mod:`.curved_surfaces`: a sphere, a cylinder) generalise (6) locally:
``h = [k d(x) n(x); 0]`` with ``d(x)`` the depth of ``x`` below the undeformed surface and
``n(x)`` the unit normal into it at the nearest surface point. Every surface has a
*nominal* ``normal`` and ``point`` (the plane's own; a curved surface's at its apex), which
is what a controller told "the normal" gets and what plane-based figures use.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from .._validation import FloatArray, positive_scalar, unit_vector, vector
from ..errors import InvalidArgument, NonFiniteValue


@runtime_checkable
class Surface(Protocol):
    """An elastic, unilateral surface, optionally frictional, that a plant accepts.

    The library's surfaces are frozen dataclasses whose constructor takes their fields: a
    run rebuilds them with ``dataclasses.replace`` (a fault's stiffness factor, the
    scenario's ``surface_friction``), and MuJoCo renders only those three kinds.

    Attributes:
        normal: Nominal unit normal into the surface (3,) (a plane's; a curved surface's
            at its apex).
        point: Nominal surface point (3,) [m] (where ``normal`` holds).
        stiffness: Normal stiffness ``k`` [N/m].
        friction: Coulomb coefficient ``μ`` >= 0.
        slip_velocity: Regularisation of the friction law [m/s].
    """

    __dataclass_fields__: ClassVar[
        dict[str, Any]
    ]  # a dataclass: ``dataclasses.replace`` rebuilds it
    normal: FloatArray
    point: FloatArray
    stiffness: float
    friction: float
    slip_velocity: float

    def penetration(self, x: FloatArray) -> float:
        """Signed depth of ``x`` below the undeformed surface [m]: > 0 inside."""
        ...

    def normal_at(self, x: FloatArray) -> FloatArray:
        """Unit normal into the surface at the surface point nearest ``x`` (3,)."""
        ...

    def wrench(
        self, x: FloatArray, out: FloatArray | None = None, velocity: FloatArray | None = None
    ) -> FloatArray:
        """Wrench ``h`` (6,) the robot exerts at the tip ``x`` [N, N m]."""
        ...

    def equilibrium_depth(self, force: float) -> float:
        """Penetration at which the normal force equals ``force`` [m]."""
        ...

    def translated(self, offset: ArrayLike) -> Surface:
        """The same surface moved by ``offset`` (3,) [m]."""
        ...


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
        if not (isinstance(x, np.ndarray) and x.shape == (3,)):
            x = vector("x", x, 3)
        x0, x1, x2 = x.tolist()
        return float(n0 * (x0 - p0) + n1 * (x1 - p1) + n2 * (x2 - p2))

    @property
    def depth_terms(self) -> tuple[float, ...]:
        """``(n_x, n_y, n_z, x0_x, x0_y, x0_z)`` as Python floats: the depth of ``x`` is
        ``n·(x − x0)`` (:meth:`penetration`), for callers that compute it inline."""
        return self._plane

    def normal_at(self, x: FloatArray) -> FloatArray:
        """The unit normal into the plane (3,): ``n`` everywhere (read-only)."""
        return self.normal

    def translated(self, offset: ArrayLike) -> ContactPlane:
        """The same plane moved by ``offset`` (3,) [m]."""
        return ContactPlane(
            self.normal,
            self.point + vector("offset", offset, 3),
            self.stiffness,
            friction=self.friction,
            slip_velocity=self.slip_velocity,
        )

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
