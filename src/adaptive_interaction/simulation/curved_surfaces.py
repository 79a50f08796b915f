"""Curved elastic surfaces: a sphere and a cylinder (eq. 6 with a local normal).

The plane's law (6) holds locally: while the tip ``x`` is inside, ``h = [k d(x) n(x); 0]``
with the depth ``d(x) = R − ρ(x)`` (``ρ`` the distance of ``x`` from the centre or the
axis, ``R`` the radius) and ``n(x)`` the unit normal *into* the surface at the nearest
surface point (towards the centre or the axis). The tip presses on the outside, as on a
table. With friction the tangential part is the plane's regularised Coulomb law about the
local normal. Each surface also has a nominal ``normal`` and ``point`` (its apex: the
point whose normal is ``normal``, the top by default), what a controller told "the
normal" gets.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from .._validation import FloatArray, positive_scalar, unit_vector, vector
from ..errors import InvalidArgument, NonFiniteValue

#: The default nominal normal: into the surface from above (the apex is the top).
DOWN = (0.0, 0.0, -1.0)


def elastic_wrench(
    normal: FloatArray,
    depth: float,
    surface: ContactSphere | ContactCylinder,
    out: FloatArray,
    velocity: FloatArray | None,
) -> FloatArray:
    """``h = [k d n + μ k d v_t / √(‖v_t‖² + ε²); 0]`` inside (``d > 0``), else zero (6,)."""
    out[3:] = 0.0
    if depth <= 0.0:
        out[:3] = 0.0
        return out
    normal_force = surface.stiffness * depth
    np.multiply(normal, normal_force, out=out[:3])
    if surface.friction > 0.0 and velocity is not None:
        tangential = velocity - float(normal @ velocity) * normal
        speed = math.sqrt(float(tangential @ tangential) + surface.slip_velocity**2)
        out[:3] += (surface.friction * normal_force / speed) * tangential
    return out


class _Curved:
    """What the sphere and the cylinder share: the wrench, the checks, the apex."""

    stiffness: float
    friction: float
    slip_velocity: float
    normal: FloatArray
    point: FloatArray

    def _init_material(self, stiffness: float, friction: float, slip_velocity: float) -> None:
        object.__setattr__(self, "stiffness", positive_scalar("stiffness", stiffness))
        object.__setattr__(self, "friction", positive_scalar("friction", friction, allow_zero=True))
        object.__setattr__(self, "slip_velocity", positive_scalar("slip_velocity", slip_velocity))

    def _radial(self, x: FloatArray) -> FloatArray:  # pragma: no cover - overridden
        raise NotImplementedError

    def _radius(self) -> float:  # pragma: no cover - overridden
        raise NotImplementedError

    def penetration(self, x: FloatArray) -> float:
        """Depth ``R − ρ(x)`` of ``x`` below the undeformed surface [m]: > 0 inside."""
        radial = self._radial(x)
        return self._radius() - math.sqrt(float(radial @ radial))

    def normal_at(self, x: FloatArray) -> FloatArray:
        """Unit normal into the surface at the surface point nearest ``x`` (3,): towards
        the centre (axis); the nominal ``normal`` at the centre (axis) itself."""
        radial = self._radial(x)
        rho = math.sqrt(float(radial @ radial))
        return self.normal.copy() if rho < 1e-12 else -radial / rho

    def wrench(
        self, x: FloatArray, out: FloatArray | None = None, velocity: FloatArray | None = None
    ) -> FloatArray:
        """Wrench ``h`` the robot exerts at the tip ``x`` (6,) [N, N m] (module docstring);
        with friction and the tip ``velocity`` (3,) [m/s], the drag along the surface."""
        out = np.zeros(6) if out is None else out
        if len(x) != 3:
            raise InvalidArgument("x", "a 3-vector [m]", f"length {len(x)}")
        radial = self._radial(x)
        rho = math.sqrt(float(radial @ radial))
        depth = self._radius() - rho
        if not math.isfinite(depth):
            raise NonFiniteValue("x", "a finite position", f"{x}")
        normal = self.normal if rho < 1e-12 else -radial / rho
        return elastic_wrench(normal, depth, self, out, velocity)  # type: ignore[arg-type]

    def equilibrium_depth(self, force: float) -> float:
        """Penetration at which the normal force equals ``force`` [m]: ``force / k``."""
        return positive_scalar("force", force, allow_zero=True) / self.stiffness


@dataclass(frozen=True)
class ContactSphere(_Curved):
    """An elastic sphere pressed from outside (e.g. a dome to probe or polish).

    Attributes:
        center: Centre (3,) [m], world frame.
        radius: Radius ``R`` [m], > 0.
        stiffness: Normal stiffness ``k`` [N/m], > 0.
        friction: Coulomb coefficient ``μ`` >= 0.
        slip_velocity: Regularisation ``ε`` of the friction law [m/s], > 0.
        normal: Nominal unit normal into the sphere (3,) (default down): the apex
            ``point = center − R normal`` is the sphere's point where the normal is it.
        point: That apex (3,) [m] (derived).
    """

    center: FloatArray
    radius: float
    stiffness: float
    friction: float
    slip_velocity: float
    normal: FloatArray
    point: FloatArray = field(init=False)

    def __init__(
        self,
        center: ArrayLike,
        radius: float,
        stiffness: float,
        friction: float = 0.0,
        slip_velocity: float = 1e-3,
        normal: ArrayLike = DOWN,
    ) -> None:
        object.__setattr__(self, "center", vector("center", center, 3).copy())
        object.__setattr__(self, "radius", positive_scalar("radius", radius))
        self._init_material(stiffness, friction, slip_velocity)
        object.__setattr__(self, "normal", unit_vector("normal", normal))
        object.__setattr__(self, "point", self.center - self.radius * self.normal)
        for array in (self.center, self.normal, self.point):
            array.flags.writeable = False

    def _radial(self, x: FloatArray) -> FloatArray:
        return np.asarray(x, dtype=float) - self.center

    def _radius(self) -> float:
        return self.radius

    def translated(self, offset: ArrayLike) -> ContactSphere:
        """The same surface moved by ``offset`` (3,) [m]."""
        return dataclasses.replace(self, center=self.center + vector("offset", offset, 3))


@dataclass(frozen=True)
class ContactCylinder(_Curved):
    """An elastic cylinder of infinite length pressed from outside (e.g. a pipe).

    Attributes:
        center: A point of the axis (3,) [m], world frame.
        axis: Unit direction of the axis (3,).
        radius: Radius ``R`` [m], > 0.
        stiffness: Normal stiffness ``k`` [N/m], > 0.
        friction: Coulomb coefficient ``μ`` >= 0.
        slip_velocity: Regularisation ``ε`` of the friction law [m/s], > 0.
        normal: Nominal unit normal into the cylinder (3,), orthogonal to the axis
            (default: down, made orthogonal to the axis); the apex line passes through
            ``point = center − R normal``.
        point: That apex point (3,) [m] (derived).

    Raises:
        InvalidArgument: ``normal`` not orthogonal to ``axis`` (or, by default, a vertical
            axis, which has no "down" normal).
    """

    center: FloatArray
    axis: FloatArray
    radius: float
    stiffness: float
    friction: float
    slip_velocity: float
    normal: FloatArray
    point: FloatArray = field(init=False)

    def __init__(
        self,
        center: ArrayLike,
        axis: ArrayLike,
        radius: float,
        stiffness: float,
        friction: float = 0.0,
        slip_velocity: float = 1e-3,
        normal: ArrayLike | None = None,
    ) -> None:
        object.__setattr__(self, "center", vector("center", center, 3).copy())
        object.__setattr__(self, "axis", unit_vector("axis", axis))
        object.__setattr__(self, "radius", positive_scalar("radius", radius))
        self._init_material(stiffness, friction, slip_velocity)
        if normal is None:
            down = np.array(DOWN)
            normal = down - float(down @ self.axis) * self.axis
            if float(np.linalg.norm(normal)) < 1e-6:
                raise InvalidArgument("normal", "a normal for a vertical axis", "None")
        unit = unit_vector("normal", normal)
        if abs(float(unit @ self.axis)) > 1e-9:
            raise InvalidArgument("normal", "a unit vector orthogonal to the axis", unit)
        object.__setattr__(self, "normal", unit)
        object.__setattr__(self, "point", self.center - self.radius * self.normal)
        for array in (self.center, self.axis, self.normal, self.point):
            array.flags.writeable = False

    def _radial(self, x: FloatArray) -> FloatArray:
        offset = np.asarray(x, dtype=float) - self.center
        return offset - float(offset @ self.axis) * self.axis

    def _radius(self) -> float:
        return self.radius

    def translated(self, offset: ArrayLike) -> ContactCylinder:
        """The same surface moved by ``offset`` (3,) [m]."""
        return dataclasses.replace(self, center=self.center + vector("offset", offset, 3))
