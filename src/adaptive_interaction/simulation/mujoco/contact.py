"""The contact plane in MuJoCo: geometry, soft-constraint settings, the wrench.

Geometry (:func:`add_surface`, :func:`place_surface`): the scenario's
:class:`~adaptive_interaction.simulation.surfaces.ContactPlane` becomes a MuJoCo plane
shifted by the tool radius ``r`` into the surface (at ``x0 + r n``, facing ``−n``), so
MuJoCo's penetration of the tool sphere equals the library's ``n·(x − x0)`` of the tip.
A :class:`~adaptive_interaction.simulation.curved_surfaces.ContactSphere` of radius ``R``
becomes a sphere of radius ``R − r`` about its centre, a
:class:`~adaptive_interaction.simulation.curved_surfaces.ContactCylinder` a capsule of
radius ``R − r`` about its axis, ``CYLINDER_HALF_LENGTH`` long each way (the tool never
reaches its caps; sphere–capsule is one of MuJoCo's analytic colliders, sphere–cylinder is
not): in each, MuJoCo's penetration of the tool sphere is the library's ``R − ρ(x)``.
One explicit contact pair (tool, plane); every geom has ``contype = conaffinity = 0``, so
nothing else collides. Frictionless (``μ = 0``): ``condim = 1``; else ``condim = 3`` with an
elliptic cone.

Stiffness (:func:`solver_parameters`): with a flat impedance ``d`` (``solimp = (d, d, …)``)
and MuJoCo's "direct" ``solref = (−s0, −s1)``, the constraint has ``K = s0/d²``,
``B = s1/d``, ``aref = −B v − K d r`` and regulariser ``R = (1 − d)/d · Â``; at rest it
carries ``f = aref/R = s0 · pen / ((1 − d) Â)``. So ``s0 = k (1 − d) Â`` gives the
stiffness ``k`` [N/m] exactly, and ``s1 = c (1 − d) Â`` a damping ``c`` [N s/m]. ``Â`` is
the tool body's ``body_invweight0``: a constant of the compiled model (computed at
``qpos0``), not the inverse effective mass of the current pose, so the static stiffness is
``k`` in every pose. (Setting it from the pose's effective mass ``1/(nᵀ J B⁻¹ Jᵀ n)``
instead is off by +84 % on the paper arm, −20 % on the xArm7.)

Sliding: MuJoCo's convex soft cone raises the normal force when the unconstrained friction
exceeds ``μ f_n`` (the tool "lifts": penetration fell from 2.1 to 0.013 mm at 0.1 m/s under
a constant push with MuJoCo's defaults). The fix, all in :class:`ContactSettings`: a low
impedance ``d = 0.001`` (MuJoCo's added contact mass ``d/((1 − d) Â)`` negligible, the
normal a plain spring), friction rows with their own slip-cancelling rate
(``solreffriction = (0, −B_f d)``, ``B_f = 100 /s``), and ``impratio = 1e6`` so static
friction stays rigid (``R_friction = R_normal / impratio``). Measured on the Panda table
(5 N, μ = 0.5, dragged at 0.1 m/s): ``f_n / (k · pen) = 1.004``, ``f_t / f_n = 0.500``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from ..._validation import FloatArray, positive_scalar
from ...errors import InvalidArgument
from ..curved_surfaces import ContactCylinder, ContactSphere
from ..surfaces import ContactPlane, Surface
from .model import TOOL_GEOM

SURFACE_GEOM = "ai_surface"
CONTACT_PAIR = "ai_contact"
CONES = ("elliptic", "pyramidal")
#: Half-length of the capsule that renders a cylinder [m] (longer than any arm's reach).
CYLINDER_HALF_LENGTH = 5.0
_GEOM_TYPES = {
    ContactPlane: mujoco.mjtGeom.mjGEOM_PLANE,
    ContactSphere: mujoco.mjtGeom.mjGEOM_SPHERE,
    ContactCylinder: mujoco.mjtGeom.mjGEOM_CAPSULE,
}


def geom_type(surface: Surface) -> mujoco.mjtGeom:
    """MuJoCo's geom type of a surface (module docstring).

    Raises:
        InvalidArgument: A surface MuJoCo cannot render (not one of the library's).
    """
    kind = _GEOM_TYPES.get(type(surface))
    if kind is None:
        known = ", ".join(k.__name__ for k in _GEOM_TYPES)
        raise InvalidArgument("contact", f"one of {known} on MuJoCo", type(surface).__name__)
    return kind


@dataclass(frozen=True)
class ContactSettings:
    """How the contact plane is rendered in MuJoCo's soft-constraint model.

    Attributes:
        impedance: Flat constraint impedance ``d`` in (0, 1) (``solimp = (d, d, …)``).
            Low values make the normal a plain spring and keep the sliding lift small.
        impratio: Friction over normal constraint stiffness (elliptic cone); large values
            keep static friction rigid (less creep).
        friction_rate: Damping rate ``B_f`` of the friction rows [1/s]. Creep under a
            tangential load falls and the sliding lift grows with it (100: the compromise).
        damping: Normal contact damping [N s/m] (0: elastic, as :class:`ContactPlane`).
        cone: ``"elliptic"`` (default) or ``"pyramidal"`` (its edges are
            ``2/(μ²(1 + μ²))`` times stiffer and ignore ``solreffriction``).
    """

    impedance: float = 0.001
    impratio: float = 1e6
    friction_rate: float = 100.0
    damping: float = 0.0
    cone: str = "elliptic"

    def __post_init__(self) -> None:
        if not 0.0 < positive_scalar("impedance", self.impedance) < 1.0:
            raise InvalidArgument("impedance", "a number in (0, 1)", self.impedance)
        positive_scalar("impratio", self.impratio)
        positive_scalar("friction_rate", self.friction_rate)
        positive_scalar("damping", self.damping, allow_zero=True)
        if self.cone not in CONES:
            raise InvalidArgument("cone", f"one of {CONES}", repr(self.cone))


def _quat_z_to(direction: FloatArray) -> FloatArray:
    """Unit quaternion (w, x, y, z) turning +z onto the unit vector ``direction``."""
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, direction)
    s, c = float(np.linalg.norm(axis)), float(z @ direction)
    if s < 1e-12:
        return np.array([1.0, 0.0, 0.0, 0.0]) if c > 0 else np.array([0.0, 1.0, 0.0, 0.0])
    quat = np.zeros(4)
    mujoco.mju_axisAngle2Quat(quat, axis / s, math.atan2(s, c))
    return quat


def add_surface(
    spec: mujoco.MjSpec,
    friction: float,
    settings: ContactSettings,
    kind: mujoco.mjtGeom = mujoco.mjtGeom.mjGEOM_PLANE,
) -> None:
    """Add the surface geom and the (tool, surface) pair; place it with :func:`place_surface`.

    Args:
        spec: The robot's spec (with the tool geom).
        friction: Coulomb coefficient ``μ`` >= 0 of tool on surface.
        settings: The cone and ``impratio``.
        kind: The geom type (:func:`geom_type`; default a plane).
    """
    spec.option.cone = (
        mujoco.mjtCone.mjCONE_ELLIPTIC
        if settings.cone == "elliptic"
        else mujoco.mjtCone.mjCONE_PYRAMIDAL
    )
    spec.option.impratio = settings.impratio
    spec.worldbody.add_geom(
        name=SURFACE_GEOM,
        type=kind,
        size=[0.0, 0.0, 1.0] if kind == mujoco.mjtGeom.mjGEOM_PLANE else [1.0, 1.0, 0.0],
        contype=0,
        conaffinity=0,
    )
    mu = max(friction, 1e-5)  # MuJoCo's floor; condim 1 ignores it
    spec.add_pair(
        name=CONTACT_PAIR,
        geomname1=TOOL_GEOM,
        geomname2=SURFACE_GEOM,
        condim=3 if friction > 0 else 1,
        friction=[mu, mu, 0.005, 1e-4, 1e-4],
    )


def solver_parameters(
    m: mujoco.MjModel, stiffness: float, settings: ContactSettings
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(solref, solimp, solreffriction)`` of the pair for a normal stiffness [N/m]
    (module docstring: ``s0 = k (1 − d) Â``, ``s1 = c (1 − d) Â``, ``B_f = friction_rate``)."""
    tool_body = m.geom_bodyid[m.geom(TOOL_GEOM).id]
    inverse_weight = float(m.body_invweight0[tool_body, 0])  # the world's is 0
    d = settings.impedance
    scale = (1.0 - d) * inverse_weight
    solref = np.array([-stiffness * scale, -settings.damping * scale])
    solimp = np.array([d, d, 0.001, 0.5, 2.0])
    solreffriction = np.array([0.0, -settings.friction_rate * d])
    return solref, solimp, solreffriction


def place_surface(
    m: mujoco.MjModel, contact: Surface, settings: ContactSettings, tool_radius: float
) -> None:
    """Move the compiled model's surface geom to ``contact`` and set its stiffness (any
    time; the geom type is fixed when the plant is built).

    Pitfall: the compiler marks a geom placed at its body's origin as ``sameframe`` and
    kinematics then copies the body's pose, ignoring ``geom_pos``; the flag is cleared.

    Raises:
        InvalidArgument: ``contact`` of another kind than the geom, or a curved surface
            whose radius is not larger than the tool's.
    """
    geom = m.geom(SURFACE_GEOM).id
    if int(m.geom_type[geom]) != int(geom_type(contact)):
        raise InvalidArgument("contact", "a surface of the kind the plant was built with", contact)
    m.geom_sameframe[geom] = 0  # mjSAMEFRAME_NONE: use geom_pos and geom_quat
    if isinstance(contact, ContactPlane):
        n = np.asarray(contact.normal, dtype=float)
        m.geom_pos[geom] = np.asarray(contact.point, dtype=float) + tool_radius * n
        m.geom_quat[geom] = _quat_z_to(-n)  # the plane's normal faces the robot
    else:
        _place_curved(m, geom, contact, tool_radius)
    pair = m.pair(CONTACT_PAIR).id
    solref, solimp, solreffriction = solver_parameters(m, contact.stiffness, settings)
    m.pair_solref[pair] = solref
    m.pair_solimp[pair] = solimp
    m.pair_solreffriction[pair] = solreffriction


def _place_curved(m: mujoco.MjModel, geom: int, contact: Surface, tool_radius: float) -> None:
    """A sphere (capsule) of radius ``R − r`` about the surface's centre (axis)."""
    assert isinstance(contact, (ContactSphere, ContactCylinder))
    radius = contact.radius - tool_radius
    if radius <= 0.0:
        raise InvalidArgument(
            "contact", f"a radius larger than the tool's ({tool_radius} m)", contact.radius
        )
    m.geom_pos[geom] = contact.center
    if isinstance(contact, ContactSphere):
        m.geom_size[geom] = [radius, 0.0, 0.0]
        m.geom_rbound[geom] = radius
    else:
        m.geom_quat[geom] = _quat_z_to(np.asarray(contact.axis, dtype=float))
        m.geom_size[geom] = [radius, CYLINDER_HALF_LENGTH, 0.0]
        m.geom_rbound[geom] = radius + CYLINDER_HALF_LENGTH


class WrenchReader:
    """The wrench the robot exerts on the environment, from MuJoCo's contact forces.

    ``[f; m]`` (6,) [N, N m] at the tip frame origin, world-aligned axes, summed over the
    tool's contacts: the force on the surface and its moment about the tip (friction acts
    at the contact point, ``tool_radius`` from the tip, and gives a moment). The same
    convention as :meth:`ContactPlane.wrench` (``n·f > 0`` when pressing); the contact
    joint torque MuJoCo applies to the arm is ``−Jᵀ h``.
    """

    def __init__(self, m: mujoco.MjModel, tip_site: int) -> None:
        self.tool = m.geom(TOOL_GEOM).id
        self.tip_site = tip_site
        self._local = np.zeros(6)

    def __call__(
        self, m: mujoco.MjModel, d: mujoco.MjData, out: FloatArray | None = None
    ) -> FloatArray:
        """The wrench at the data's current state, written into ``out`` if given (sums
        of a few contacts in Python floats: a NumPy call per 3-vector costs more)."""
        out = np.zeros(6) if out is None else out
        fx = fy = fz = mx = my = mz = 0.0
        tool, local = self.tool, self._local
        tip = None
        for i in range(d.ncon):
            con = d.contact[i]
            if (con.geom1 != tool and con.geom2 != tool) or con.efc_address < 0:
                continue
            if tip is None:
                tip = d.site_xpos[self.tip_site].tolist()
            mujoco.mj_contactForce(m, d, i, local)
            # Rows of con.frame are the contact axes (first: the normal, from geom1 to
            # geom2); mj_contactForce gives the force geom1 exerts on geom2, in those axes.
            a = con.frame.tolist()
            l0, l1, l2, l3, l4, l5 = local.tolist()
            sign = -1.0 if con.geom2 == tool else 1.0  # on the tool: the robot's is opposite
            f0 = sign * (a[0] * l0 + a[3] * l1 + a[6] * l2)
            f1 = sign * (a[1] * l0 + a[4] * l1 + a[7] * l2)
            f2 = sign * (a[2] * l0 + a[5] * l1 + a[8] * l2)
            px, py, pz = con.pos.tolist()
            rx, ry, rz = px - tip[0], py - tip[1], pz - tip[2]
            fx, fy, fz = fx + f0, fy + f1, fz + f2
            mx += ry * f2 - rz * f1 + sign * (a[0] * l3 + a[3] * l4 + a[6] * l5)
            my += rz * f0 - rx * f2 + sign * (a[1] * l3 + a[4] * l4 + a[7] * l5)
            mz += rx * f1 - ry * f0 + sign * (a[2] * l3 + a[5] * l4 + a[8] * l5)
        out[:] = (fx, fy, fz, mx, my, mz)
        return out
