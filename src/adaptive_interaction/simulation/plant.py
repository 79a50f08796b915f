"""The plant: what a simulation closes the loop around.

:class:`Plant` is the protocol every plant implements (``reset``, ``step(tau, dt)``, the
state ``q``, ``dq``, the tip position and the true contact wrench). :class:`PinocchioPlant`
is the built-in one: it integrates ``B q̈ + C q̇ + F q̇ + F_c s(q̇) + g = u − Jᵀ h`` (eq. 1)
with Pinocchio's articulated-body algorithm (``aba``, which includes the rotor inertia
``model.armature``); viscous and Coulomb friction (``model.damping``, ``model.friction``;
no Pinocchio algorithm applies them) and the contact wrench are added to the torque
(:mod:`.applied_torque`). The torque is held constant over a control period (zero-order
hold) while the plant takes ``substeps`` classical Runge–Kutta 4 steps (:mod:`.integrators`:
on the stacked state, in Python floats for two joints, or with ``pin.integrate`` for
continuous joints), or semi-implicit Euler steps. Everything is deterministic.
"""

from __future__ import annotations

import math
from typing import Protocol, runtime_checkable

import numpy as np
import pinocchio as pin

from .._validation import FloatArray, integer, positive_scalar, vector
from ..control.gains import mass_matrix
from ..errors import InvalidArgument, ModelError, SimulationDiverged
from ..robot import Robot
from .applied_torque import AppliedTorque
from .friction_stiffness import COULOMB_VELOCITY, warn_if_stiff
from .integrators import ImplicitEuler, StackedRK4, TwoJointRK4, rk4_on_manifold
from .surfaces import Surface

INTEGRATORS = ("rk4", "implicit-euler")


@runtime_checkable
class Plant(Protocol):
    """A simulated arm: state, a torque step, the tip and the true contact wrench.

    Attributes:
        q: Configuration (nq,) [rad], Pinocchio's convention and joint order.
        dq: Velocity (nv,) [rad/s].

    A plant may also report ``coulomb_velocity`` (a float or (nv,) [rad/s]), the velocity
    scale of its Coulomb friction law: :func:`~.run.simulate` gives it to the controller's
    smooth sign (:func:`coulomb_velocity_of`); both built-in plants do.
    """

    q: FloatArray
    dq: FloatArray

    def reset(self, q: FloatArray, dq: FloatArray | None = None) -> None:
        """Set the state ``(q, q̇)`` (``q̇ = 0`` by default)."""
        ...

    def step(self, tau: FloatArray, dt: float) -> None:
        """Advance by ``dt`` [s] with the joint torque ``tau`` (nv,) [N m] held."""
        ...

    def tip_position(self) -> FloatArray:
        """The tip frame's origin in the world (3,) [m], at the current state."""
        ...

    def contact_wrench(self, out: FloatArray | None = None) -> FloatArray:
        """The wrench (6,) the robot exerts on the environment at the tip, world-aligned
        ``[f; m]`` [N, N m], at the current state."""
        ...


def coulomb_velocity_of(plant: object) -> float | FloatArray:
    """The velocity scale of ``plant``'s Coulomb friction law [rad/s] (its
    ``coulomb_velocity``), else the regressor's default :data:`COULOMB_VELOCITY`."""
    return getattr(plant, "coulomb_velocity", COULOMB_VELOCITY)


class PinocchioPlant:
    """The built-in plant: Pinocchio's rigid-body dynamics, joint friction, the contact surface.

    Args:
        robot: The true robot (its model is the plant; may differ from the controller's).
        contact: The environment (a :class:`~.surfaces.Surface`: a plane, a sphere, a
            cylinder), or ``None`` for free space.
        coulomb_velocity: Velocity scale of the smooth Coulomb sign ``tanh(q̇ / v_c)`` [rad/s].
        integrator: ``"rk4"`` (classical Runge–Kutta, default) or ``"implicit-euler"``
            (semi-implicit Euler with the viscous friction implicit: stable whatever the
            ratio of friction to inertia).
        torque_saturation: Clip the applied torque at the model's effort limits (joints
            whose limit is 0 or inf are not clipped).
        substeps: Integrator steps per :meth:`step` (the control period), >= 1.

    The state ``q``, ``dq`` is replaced by :meth:`step` and :meth:`reset`, never written in
    place: the tip's placement at the state is cached by identity, so set a state with
    :meth:`reset` rather than by editing ``plant.q`` in place.

    The plant simulates a copy of the robot's model taken when it is built (:attr:`model`):
    for another model (a payload, other friction), build a new plant (:meth:`with_payload`
    does); edits to the robot's model do not reach this one.
    """

    #: :meth:`step` refuses a step that makes the state non-finite (``simulate`` relies on it).
    checks_state = True

    def __init__(
        self,
        robot: Robot,
        contact: Surface | None,
        coulomb_velocity: float = COULOMB_VELOCITY,
        integrator: str = "rk4",
        torque_saturation: bool = False,
        substeps: int = 1,
    ) -> None:
        if not isinstance(robot, Robot):
            raise InvalidArgument("robot", "an adaptive_interaction.Robot", type(robot).__name__)
        self.substeps = substeps
        self.integrator = integrator
        self._stiffness_checked = False  # (the friction's stiffness, at the first step)
        self.robot = robot
        self.model: pin.Model = robot.model.copy()  # (the plant's own: see the class's note)
        self.data: pin.Data = self.model.createData()
        self._frame = robot.tip_frame_id
        self._torque = AppliedTorque(
            self.model,
            self.data,
            self._frame,
            positive_scalar("coulomb_velocity", coulomb_velocity),
            None,
        )
        self.contact = contact
        self._vector_q = robot.nq == robot.nv
        effort = np.asarray(self.model.effortLimit, dtype=float)
        self.torque_limit: FloatArray | None = (
            np.where((effort > 0) & np.isfinite(effort), effort, np.inf)
            if torque_saturation
            else None
        )
        self.q = pin.neutral(self.model)
        self.dq = np.zeros(self.model.nv)
        # The tip's world position: a view of data.oMf that follows every update of it.
        self._tip = self._torque.tip
        self._placed: FloatArray | None = None  # the state the tip is placed at
        self._rk4 = StackedRK4(self.model.nv) if self._vector_q else None
        pair = robot.nq == robot.nv == 2
        self._pair_rk4 = TwoJointRK4(self.model, self.data, self._torque) if pair else None
        self._implicit: ImplicitEuler | None = None
        self._own_class_dynamics = type(self).acceleration is PinocchioPlant.acceleration

    @property
    def contact(self) -> Surface | None:
        """The environment (a :class:`~.surfaces.Surface`), or ``None`` for free space."""
        return self._torque.contact

    @contact.setter
    def contact(self, surface: Surface | None) -> None:
        # A fault sets the surface every step; the Surface protocol's check costs ~18 µs.
        if surface is self._torque.contact:
            return
        if surface is not None and not isinstance(surface, Surface):
            raise InvalidArgument("contact", "a Surface or None", type(surface).__name__)
        self._torque.contact = surface

    @property
    def coulomb_velocity(self) -> float:
        """Velocity scale ``v_c`` of the smooth Coulomb sign ``tanh(q̇ / v_c)`` [rad/s]."""
        return self._torque.coulomb_velocity

    @coulomb_velocity.setter
    def coulomb_velocity(self, value: float) -> None:
        self._torque.coulomb_velocity = positive_scalar("coulomb_velocity", value)

    def _own_dynamics(self) -> bool:
        """Whether ``acceleration`` is this class's (a subclass's or an instance's own is
        integrated through it, by the NumPy RK4)."""
        return self._own_class_dynamics and "acceleration" not in self.__dict__

    def reset(self, q: FloatArray, dq: FloatArray | None = None) -> None:
        """Set the state ``(q, q̇)`` (unit (cos, sin) pairs on continuous joints)."""
        q = vector("q", q, self.model.nq)
        if not self._vector_q and not pin.isNormalized(self.model, q, 1e-6):
            raise InvalidArgument(
                "q", "unit (cos, sin) pairs on continuous joints (pinocchio.normalize)", q
            )
        self.q = q.copy()
        self.dq = np.zeros(self.model.nv) if dq is None else vector("dq", dq, self.model.nv).copy()

    def _place(self, q: FloatArray) -> None:
        """Place the tip at ``q`` (``data.oMf``, read through the view ``_tip``). The
        placement of the current state is kept until the state changes (:meth:`step` and
        :meth:`reset` make new arrays; the state is never written in place), so the log's
        wrench and tip position cost one forward kinematics."""
        if q is not self._placed:
            pin.forwardKinematics(self.model, self.data, q)
            pin.updateFramePlacement(self.model, self.data, self._frame)
            self._placed = q

    def _place_at(self, q: FloatArray | None) -> FloatArray:
        """Place the tip at the current state (cached) or at a given ``q`` (nq,), checked
        and placed every time (a caller's array may change in place); return the q used."""
        if q is None:
            self._place(self.q)
            return self.q
        q = vector("q", q, self.model.nq)
        self._place(q)
        self._placed = None  # (the cache is for the state only)
        return q

    def tip_position(self, q: FloatArray | None = None) -> FloatArray:
        """Tip position [m] (3,) at ``q`` (default: the current state), a copy."""
        self._place_at(q)
        return self._tip.copy()

    def contact_wrench(
        self, out: FloatArray | None = None, q: FloatArray | None = None
    ) -> FloatArray:
        """True wrench ``h`` (6,) the robot exerts on the environment [N, N m], at ``q``
        (default: the current state); written into ``out`` if given."""
        if out is None:
            out = np.zeros(6)
        elif not (isinstance(out, np.ndarray) and out.shape == (6,) and out.dtype == np.float64):
            raise InvalidArgument("out", "a float64 array of shape (6,)", repr(out))
        if self.contact is None:
            out[:] = 0.0
            return out
        if self.contact.friction > 0.0:
            q = self.q if q is None else vector("q", q, self.model.nq)
            velocity = self._tip_velocity(q, self.dq)  # (and the tip's placement)
            return self.contact.wrench(self._tip, out, velocity)
        self._place_at(q)
        if self._torque.simple_contact:  # (~3 µs less than ContactPlane.wrench)
            return self._torque.plane_wrench(out)
        return self.contact.wrench(self._tip, out)

    def _tip_velocity(self, q: FloatArray, dq: FloatArray) -> FloatArray:
        """Linear velocity of the tip, world-aligned (3,) [m/s] (updates the kinematics)."""
        J = pin.computeFrameJacobian(self.model, self.data, q, self._frame, pin.LOCAL_WORLD_ALIGNED)
        self._placed = q if q is self.q else None  # (the cache is for the state only)
        return J[:3] @ dq

    @property
    def integrator(self) -> str:
        """``"rk4"`` or ``"implicit-euler"`` (checked when set)."""
        return self._integrator

    @integrator.setter
    def integrator(self, value: str) -> None:
        if value not in INTEGRATORS:
            raise InvalidArgument("integrator", f"one of {INTEGRATORS}", repr(value))
        self._integrator = value

    @property
    def substeps(self) -> int:
        """Integrator steps per :meth:`step`, >= 1 (checked when set)."""
        return self._substeps

    @substeps.setter
    def substeps(self, value: int) -> None:
        self._substeps = _substeps(value)

    def with_payload(self, mass: float) -> PinocchioPlant:
        """The same plant, in the same state, with a point payload of ``mass`` [kg] at the
        tip (:meth:`~adaptive_interaction.robot.Robot.with_payload`)."""
        loaded = PinocchioPlant(
            self.robot.with_payload(mass),
            self.contact,
            self.coulomb_velocity,
            self.integrator,
            self.torque_limit is not None,
            self.substeps,
        )
        loaded.torque_limit = self.torque_limit  # (a limit set on this plant is kept)
        loaded.reset(self.q, self.dq)
        return loaded

    def acceleration(self, q: FloatArray, dq: FloatArray, tau: FloatArray) -> FloatArray:
        """``q̈`` from (1) for torque ``tau`` [N m] at state ``(q, q̇)``."""
        self._placed = None  # (a contact's Jacobian call places the tip at q)
        return pin.aba(self.model, self.data, q, dq, self._torque.array(q, dq, tau))

    def step(self, tau: FloatArray, dt: float, substeps: int | None = None) -> None:
        """Advance the state by ``dt`` [s] with the torque ``tau`` [N m] (nv,) held, in
        ``substeps`` (default :attr:`substeps`) steps of the plant's integrator."""
        if not (
            isinstance(tau, np.ndarray) and tau.shape == (self.model.nv,) and np.isfinite(tau).all()
        ):
            tau = vector("tau", tau, self.model.nv)  # NaN or inf: NonFiniteValue, state kept
        if self.torque_limit is not None:  # two ufuncs: np.clip's wrapper costs ~2 µs more
            tau = np.minimum(tau, self.torque_limit)
            np.maximum(tau, -self.torque_limit, out=tau)
        if not (isinstance(dt, float) and 0.0 < dt < math.inf):
            dt = positive_scalar("dt", dt)
        substeps = self.substeps if substeps is None else _substeps(substeps)
        if not self._stiffness_checked:
            self._stiffness_checked = True
            warn_if_stiff(self.robot, self.q, dt, substeps, self._integrator)
        before = self.q, self.dq
        self._integrate(tau, dt / substeps, substeps)
        if not math.isfinite(float(self.q.dot(self.q)) + float(self.dq.dot(self.dq))):
            self.q, self.dq = before  # (both are >= 0: the sum is finite iff both are)
            raise SimulationDiverged(
                f"plant: a step of {dt:g} s with torque {tau} made the state non-finite "
                f"({_cause(self.robot, before[0])}); the state is kept"
            )

    def _integrate(self, tau: FloatArray, h: float, substeps: int) -> None:
        """``substeps`` steps of ``h`` [s] of the plant's integrator (new state arrays)."""
        self._placed = None  # (the stages' Jacobian calls move the tip)
        if self.integrator == "implicit-euler":
            if self._implicit is None:  # (a model copy: made at the first implicit step)
                self._implicit = ImplicitEuler(self.model, self._torque)
            self.q, self.dq = self._implicit.integrate(self.q, self.dq, tau, h, substeps)
        elif self._pair_rk4 is not None and self._torque.simple_contact and self._own_dynamics():
            self.q, self.dq = self._pair_rk4.integrate(self.q, self.dq, tau, h, substeps)
        elif self._rk4 is not None:
            self.q, self.dq = self._rk4.integrate(
                self.q, self.dq, tau, h, substeps, self.acceleration
            )
        else:
            self.q, self.dq = rk4_on_manifold(
                self.model, self.q, self.dq, tau, h, substeps, self.acceleration
            )


def _cause(robot: Robot, q: FloatArray) -> str:
    """Why a step from ``q`` diverged, as far as the model tells: a joint that moves no
    mass (a singular mass matrix, named), else the torque or the step."""
    try:
        mass_matrix(robot, q)
    except ModelError as error:
        return str(error).removeprefix("robot: ")
    return "the torque or the step is too large"


def _substeps(value: object) -> int:
    return integer("substeps", value, minimum=1)
