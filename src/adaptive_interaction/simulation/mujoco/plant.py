""":class:`MujocoPlant`: the arm and its surface simulated by MuJoCo, behind the
:class:`~adaptive_interaction.simulation.plant.Plant` protocol.

An independent engine for the library's claims: MuJoCo compiles the same URDF with its
own parser (:mod:`.model`), its own articulated dynamics (checked equal to Pinocchio's at
build time, :mod:`.check`), its own soft contact (:mod:`.contact`) and its own dry joint
friction (``frictionloss``). States are exchanged in Pinocchio's joint order and
convention (continuous joints as ``(cos θ, sin θ)``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np

from ..._validation import FloatArray, integer, positive_scalar, vector
from ...errors import InvalidArgument, ModelError
from ...robot import Robot
from ..surfaces import Surface
from .check import check_dynamics
from .contact import ContactSettings, WrenchReader, add_surface, geom_type, place_surface
from .friction import friction_velocity_scale
from .joint_map import JointMap
from .model import TIP_SITE, build_spec, copy_inertias
from .stepper import MujocoStepper

INERTIAS = ("urdf", "model")


class MujocoPlant:
    """The arm and its contact surface simulated by MuJoCo.

    Args:
        robot: The true robot. MuJoCo rebuilds it from ``robot.urdf_path`` with its locked
            joints, and the Pinocchio model gives damping, armature, Coulomb friction and
            the tip frame; it is also the reference of the build-time check.
        contact: The surface (a plane, a sphere or a cylinder: its geometry and
            stiffness [N/m]; :mod:`.contact`), or ``None`` for free space.
        surface_friction: Coulomb coefficient ``μ`` of tool on surface (0: frictionless);
            default the contact's ``friction``. It is fixed when the plant is built:
            :attr:`contact` reports it, and a surface of another ``μ`` is refused.
        integrator: ``"rk4"`` (MuJoCo's RK4, default) or ``"implicit-euler"`` (MuJoCo's
            ``implicitfast``: damping implicit, stable with heavy damping on light wrists);
            also ``"implicitfast"``, ``"implicit"``, ``"euler"``.
        substeps: MuJoCo steps per :meth:`step` (the control period), >= 1.
        torque_saturation: Clip the torque at the model's effort limits (as
            :class:`~..plant.PinocchioPlant`).
        tool_radius: Radius of the tool sphere at the tip [m].
        contact_settings: MuJoCo's contact parameters (:class:`.ContactSettings`).
        inertias: ``"urdf"`` (default: MuJoCo's own reading of the URDF) or ``"model"``
            (the Pinocchio model's inertias written into MuJoCo's bodies: for a true
            robot whose inertias are not the URDF's, e.g. with a payload). A URDF whose
            inertias MuJoCo's compiler refuses (PR2's ``sensor_mount_link`` breaks the
            triangle inequality; the finger_edu's lower link has a zero principal moment)
            is read with placeholder inertias and then given the model's, so MuJoCo
            simulates the URDF's own values, checked like any other.
        check_rtol: Tolerance of the build-time check, relative to the largest entry.
        check_count: Number of states of the check.

    Raises:
        PlantMismatch: MuJoCo's mass matrix, bias forces or tip position differ from
            Pinocchio's (naming the worst entry), or the joints do not correspond.
    """

    #: :meth:`step` refuses a step that makes the state non-finite (``simulate`` relies on it).
    checks_state = True

    def __init__(
        self,
        robot: Robot,
        contact: Surface | None,
        *,
        surface_friction: float | None = None,
        integrator: str = "rk4",
        substeps: int = 1,
        torque_saturation: bool = False,
        tool_radius: float = 0.005,
        contact_settings: ContactSettings | None = None,
        inertias: str = "urdf",
        check_rtol: float = 1e-9,
        check_count: int = 4,
    ) -> None:
        if inertias not in INERTIAS:
            raise InvalidArgument("inertias", f"one of {INERTIAS}", repr(inertias))
        self.robot = robot
        if surface_friction is None:
            surface_friction = 0.0 if contact is None else contact.friction
        self.options: dict[str, Any] = {
            "surface_friction": positive_scalar(
                "surface_friction", surface_friction, allow_zero=True
            ),
            "integrator": integrator,
            "substeps": integer("substeps", substeps, minimum=1),
            "torque_saturation": bool(torque_saturation),
            "tool_radius": positive_scalar("tool_radius", tool_radius),
            "contact_settings": contact_settings or ContactSettings(),
            "inertias": inertias,
        }
        self.settings: ContactSettings = self.options["contact_settings"]
        self.tool_radius = float(tool_radius)
        self._has_surface = contact is not None
        self._surface_geom = None if contact is None else geom_type(contact)
        self.model, inertias = _compile(
            lambda placeholders: self._spec(
                robot, integrator, float(surface_friction), placeholders
            ),
            inertias,
            robot.name,
        )
        self.data = mujoco.MjData(self.model)
        if inertias == "model":
            copy_inertias(self.model, robot.model)
            mujoco.mj_setConst(self.model, self.data)
        self._contact: Surface | None = None
        mu = self.options["surface_friction"]
        if contact is not None and contact.friction != mu:  # (a plane, sphere or cylinder)
            contact = dataclasses.replace(contact, friction=mu)
        self.contact = contact
        self.joints = JointMap(robot.model, self.model)
        #: The velocity scale of MuJoCo's joint friction law per DOF (nv,) [rad/s]
        #: (:mod:`.friction`): the controller's smooth sign takes it in a simulation.
        self.coulomb_velocity = friction_velocity_scale(self.model, self.joints.dof)
        self._tip_site = self.model.site(TIP_SITE).id
        self._wrench = WrenchReader(self.model, self._tip_site)
        self._stepper = MujocoStepper(self.model, self.data, self.joints.dof)
        effort = np.asarray(robot.model.effortLimit, dtype=float)
        self.torque_limit: FloatArray | None = (
            np.where((effort > 0) & np.isfinite(effort), effort, np.inf)
            if torque_saturation
            else None
        )
        self.check_report = check_dynamics(
            robot,
            self.model,
            self.data,
            lambda q, dq: self.joints.write(self.data, q, dq),
            self.joints.dof,
            self._tip_site,
            rtol=check_rtol,
            count=check_count,
        )
        self.reset(None)

    def _spec(
        self, robot: Robot, integrator: str, friction: float, placeholders: bool
    ) -> mujoco.MjSpec:
        """MuJoCo's spec of the arm, its tool and (with a contact) the surface."""
        spec = build_spec(
            robot,
            timestep=1e-3,
            integrator=integrator,
            tool_radius=self.tool_radius,
            placeholder_inertias=placeholders,
        )
        if self._surface_geom is not None:
            add_surface(spec, friction, self.settings, self._surface_geom)
        return spec

    # ------------------------------------------------------------------------ the state
    @property
    def q(self) -> FloatArray:
        """Configuration (nq,) in Pinocchio's order and convention [rad, m] (a copy)."""
        return self.joints.configuration(self.data)

    @q.setter
    def q(self, value: FloatArray) -> None:
        self.reset(value, self.dq)

    @property
    def dq(self) -> FloatArray:
        """Velocity (nv,) in Pinocchio's order [rad/s, m/s] (a copy)."""
        return self.joints.velocity(self.data)

    @dq.setter
    def dq(self, value: FloatArray) -> None:
        self.reset(self.q, value)

    @property
    def substeps(self) -> int:
        """MuJoCo steps per :meth:`step`, >= 1 (checked when set; :meth:`with_payload`
        keeps it)."""
        return int(self.options["substeps"])

    @substeps.setter
    def substeps(self, value: int) -> None:
        self.options["substeps"] = integer("substeps", value, minimum=1)

    @property
    def contact(self) -> Surface | None:
        """The surface; setting it moves MuJoCo's surface geom and sets its stiffness (a
        surface step; the same kind of surface), ``None`` turns the contact off."""
        return self._contact

    @contact.setter
    def contact(self, value: Surface | None) -> None:
        if value is not None and not self._has_surface:
            raise InvalidArgument("contact", "None: this plant was built without a surface", value)
        mu = self.options["surface_friction"]
        if value is not None and value.friction != mu:
            raise InvalidArgument(
                "contact",
                f"a surface of this plant's friction μ = {mu:g} (plant.contact.translated(...) "
                "keeps it; another μ needs a new plant)",
                value.friction,
            )
        disable = int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
        if value is None:
            self.model.opt.disableflags |= disable
        else:
            self.model.opt.disableflags &= ~disable
            place_surface(self.model, value, self.settings, self.tool_radius)
        self._contact = value
        mujoco.mj_forward(self.model, self.data)

    # ------------------------------------------------------------------------- protocol
    def reset(self, q: FloatArray | None, dq: FloatArray | None = None) -> None:
        """Set the state ``(q, q̇)`` (Pinocchio order; default neutral, at rest)."""
        model = self.robot.model
        q = self.joints.neutral() if q is None else vector("q", q, model.nq)
        dq = np.zeros(model.nv) if dq is None else vector("dq", dq, model.nv)
        mujoco.mj_resetData(self.model, self.data)
        self.joints.write(self.data, q, dq)
        mujoco.mj_forward(self.model, self.data)

    def step(self, tau: FloatArray, dt: float) -> None:
        """Advance by ``dt`` [s] with the joint torque ``tau`` (nv,) [N m] held, in
        :attr:`substeps` MuJoCo steps of ``dt / substeps``.

        The data is left evaluated (``mj_forward``) at the new state, so
        :meth:`tip_position` and :meth:`contact_wrench` are current; the first substep only
        re-runs the acceleration stage for the new torque (bitwise the same as ``mj_step``).
        """
        nv = self.robot.model.nv
        if not (isinstance(tau, np.ndarray) and tau.shape == (nv,) and np.isfinite(tau).all()):
            tau = vector("tau", tau, nv)  # NaN or inf: NonFiniteValue, state kept
        if self.torque_limit is not None:
            tau = np.clip(tau, -self.torque_limit, self.torque_limit)
        if not (isinstance(dt, float) and 0.0 < dt < math.inf):
            dt = positive_scalar("dt", dt)
        self._stepper.advance(tau, dt, self.substeps)

    def tip_position(self) -> FloatArray:
        """The tip frame's origin in the world (3,) [m], at the current state (a copy)."""
        return np.array(self.data.site_xpos[self._tip_site])

    def contact_wrench(self, out: FloatArray | None = None) -> FloatArray:
        """The wrench (6,) the robot exerts on the surface at the tip, world-aligned
        ``[f; m]`` [N, N m], from MuJoCo's contact forces at the current state
        (:class:`.WrenchReader`)."""
        return self._wrench(self.model, self.data, out)

    def with_payload(self, mass: float) -> MujocoPlant:
        """The same plant, in the same state, with a point payload of ``mass`` [kg] at the
        tip (:meth:`~adaptive_interaction.robot.Robot.with_payload`), the inertias
        written from that robot's model and checked."""
        options = {**self.options, "inertias": "model"}
        loaded = MujocoPlant(self.robot.with_payload(mass), self.contact, **options)
        loaded.reset(self.q, self.dq)
        return loaded


def _compile(
    make_spec: Callable[[bool], mujoco.MjSpec], inertias: str, name: str
) -> tuple[mujoco.MjModel, str]:
    """Compile ``make_spec(False)``; where MuJoCo refuses the URDF's inertias, compile
    ``make_spec(True)`` (placeholder inertias) and have the caller write the Pinocchio
    model's (``"model"``)."""
    try:
        return make_spec(False).compile(), inertias
    except ValueError as error:
        if "inertia" not in str(error):
            raise ModelError(f"robot: MuJoCo cannot compile {name}: {error}") from error
    try:
        return make_spec(True).compile(), "model"
    except ValueError as error:  # e.g. a moving body without mass
        hint = (
            " (a moving link whose <inertial> has zero mass: give it a small one, or drop the"
            " <inertial> (a link without one is compiled with a placeholder); the built-in"
            " plant runs massless links)"
            if "mass and inertia" in str(error)
            else ""
        )
        detail = "; ".join(str(error).splitlines())  # one line, as every error here
        raise ModelError(f"robot: MuJoCo cannot compile {name}: {detail}{hint}") from error
