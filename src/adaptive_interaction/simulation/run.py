"""Closed-loop simulation: the plant (1) with contact (5)–(6), the controller, the references.

The plant integrates ``B q̈ + C q̇ + F q̇ + F_c s(q̇) + g = u − Jᵀ h`` with Pinocchio's
articulated-body algorithm (``aba``, which includes the rotor inertia ``model.armature``);
viscous and Coulomb friction (``model.damping``, ``model.friction``; no Pinocchio algorithm
applies them) and the contact wrench are added to the torque. The torque is held constant
over a control period (zero-order hold) while the plant takes ``physics_substeps`` classical
Runge–Kutta 4 steps. Everything is deterministic.
"""

from __future__ import annotations

import dataclasses
import json
import math
import warnings
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from .._validation import FloatArray, positive_scalar, vector
from ..control import PARAMETRIZATIONS, AdaptiveInteractionController, Gains, Phase
from ..control.contact_detection import ContactDetection, ContactDetector
from ..control.force_loop import ForceLoop
from ..control.safeguards import Safeguards
from ..dynamics.regressor import Regressor
from ..errors import InsufficientExcitation, InvalidArgument, NotObservable, SimulationDiverged
from ..estimation.excitation import ExcitationMonitor
from ..estimation.observer import MAX_GAIN_STEP, MomentumObserver
from ..reference.clik import ClosedLoopIK
from ..reference.paths import InverseKinematics, JointTrajectory, LinearPath, RestToRestTour
from ..robot import Robot
from .faults import Faults
from .surfaces import ContactPlane

ProgressCallback = Callable[[int, int], None]
#: Called every control step as ``monitor(t, q, h, h_hat, phase)`` (e.g. a live viewer).
StepMonitor = Callable[[float, FloatArray, FloatArray, FloatArray, str], None]


class Plant:
    """The simulated arm: rigid-body dynamics, joint friction and the contact plane.

    Args:
        robot: The true robot (its model is the plant; may differ from the controller's).
        contact: The environment, or ``None`` for free space.
        coulomb_velocity: Velocity scale of the smooth Coulomb sign ``tanh(q̇ / v_c)`` [rad/s].
        integrator: ``"rk4"`` (classical Runge–Kutta, default) or ``"implicit-euler"``
            (semi-implicit Euler with the viscous friction implicit: stable whatever the
            ratio of friction to inertia).
        torque_saturation: Clip the applied torque at the model's effort limits (joints
            whose limit is 0 or inf are not clipped).
    """

    def __init__(
        self,
        robot: Robot,
        contact: ContactPlane | None,
        coulomb_velocity: float = 0.01,
        integrator: str = "rk4",
        torque_saturation: bool = False,
    ) -> None:
        if integrator not in INTEGRATORS:
            raise InvalidArgument("integrator", f"one of {INTEGRATORS}", repr(integrator))
        self.integrator = integrator
        self._implicit_model: pin.Model | None = None
        self._implicit_data: pin.Data | None = None
        self.robot = robot
        self.model: pin.Model = robot.model
        self.data: pin.Data = robot.model.createData()
        self.contact = contact
        self.coulomb_velocity = positive_scalar("coulomb_velocity", coulomb_velocity)
        self._frame = robot.tip_frame_id
        self._has_coulomb = bool(np.any(self.model.friction != 0))
        self._vector_q = robot.nq == robot.nv
        self._wrench = np.zeros(6)
        effort = np.asarray(self.model.effortLimit, dtype=float)
        self.torque_limit: FloatArray | None = (
            np.where((effort > 0) & np.isfinite(effort), effort, np.inf)
            if torque_saturation
            else None
        )
        self.q = pin.neutral(self.model)
        self.dq = np.zeros(self.model.nv)

    def reset(self, q: FloatArray, dq: FloatArray | None = None) -> None:
        """Set the state ``(q, q̇)``."""
        self.q = vector("q", q, self.model.nq).copy()
        self.dq = np.zeros(self.model.nv) if dq is None else vector("dq", dq, self.model.nv).copy()

    def tip_position(self, q: FloatArray) -> FloatArray:
        """Tip position [m] at ``q`` (a copy)."""
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self._frame].translation.copy()

    def contact_wrench(self, q: FloatArray, out: FloatArray | None = None) -> FloatArray:
        """True wrench ``h`` (6,) the robot exerts on the environment at ``q`` [N, N m]."""
        out = np.zeros(6) if out is None else out
        if self.contact is None:
            out[:] = 0.0
            return out
        pin.forwardKinematics(self.model, self.data, q)
        x = pin.updateFramePlacement(self.model, self.data, self._frame).translation
        return self.contact.wrench(x, out)

    def acceleration(self, q: FloatArray, dq: FloatArray, tau: FloatArray) -> FloatArray:
        """``q̈`` from (1) for torque ``tau`` [N m] at state ``(q, q̇)``."""
        return pin.aba(self.model, self.data, q, dq, self._generalized_force(q, dq, tau))

    def _generalized_force(self, q: FloatArray, dq: FloatArray, tau: FloatArray) -> FloatArray:
        """``u − F q̇ − F_c s(q̇) − Jᵀ h``: everything but the rigid-body terms [N m]."""
        model, data = self.model, self.data
        total = tau - model.damping * dq
        if self._has_coulomb:
            total -= model.friction * np.tanh(dq / self.coulomb_velocity)
        if self.contact is not None:
            pin.forwardKinematics(model, data, q)
            x = pin.updateFramePlacement(model, data, self._frame).translation
            if self.contact.penetration(x) > 0.0:
                h = self.contact.wrench(x, self._wrench)
                J = pin.computeFrameJacobian(model, data, q, self._frame, pin.LOCAL_WORLD_ALIGNED)
                total -= h @ J
        return total

    def _advance(self, q: FloatArray, dq: FloatArray, dt: float) -> FloatArray:
        if self._vector_q:
            return q + dq * dt
        return pin.integrate(self.model, q, dq * dt)

    def step(self, tau: FloatArray, dt: float, substeps: int = 1) -> None:
        """Advance the state by ``dt`` [s] with the torque ``tau`` held, in ``substeps``
        steps of the plant's integrator."""
        if not (isinstance(tau, np.ndarray) and tau.shape == (self.model.nv,)):
            tau = vector("tau", tau, self.model.nv)
        if self.torque_limit is not None:
            tau = np.clip(tau, -self.torque_limit, self.torque_limit)
        if not (isinstance(dt, float) and 0.0 < dt < math.inf):
            dt = positive_scalar("dt", dt)
        if isinstance(substeps, bool) or not isinstance(substeps, int) or substeps < 1:
            raise InvalidArgument("substeps", "an integer >= 1", repr(substeps))
        h = dt / substeps
        if self.integrator == "implicit-euler":
            self._implicit_euler(tau, h, substeps)
            return
        q, dq = self.q, self.dq
        for _ in range(substeps):
            a1 = self.acceleration(q, dq, tau)
            v2 = dq + 0.5 * h * a1
            q2 = self._advance(q, dq, 0.5 * h)
            a2 = self.acceleration(q2, v2, tau)
            v3 = dq + 0.5 * h * a2
            q3 = self._advance(q, v2, 0.5 * h)
            a3 = self.acceleration(q3, v3, tau)
            v4 = dq + h * a3
            q4 = self._advance(q, v3, h)
            a4 = self.acceleration(q4, v4, tau)
            q = self._advance(q, (dq + 2.0 * v2 + 2.0 * v3 + v4) / 6.0, h)
            dq = dq + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        self.q, self.dq = q, dq

    def _implicit_euler(self, tau: FloatArray, h: float, substeps: int) -> None:
        """Semi-implicit Euler, linearly implicit in the joint friction.

        With ``D = F + F_c s'(q̇)`` the friction's slope, ``(B + h D)(q̇⁺ − q̇) = h (u − F q̇
        − F_c s(q̇) − ...)``: ``aba`` on a model whose armature is raised by ``h D`` computes
        exactly that, so joints whose friction is large against their inertia (``D / B ≫
        1/h``: light wrists with URDF damping and Coulomb friction) stay stable.
        """
        if self._implicit_model is None:
            self._implicit_model = self.model.copy()
            self._implicit_data = self._implicit_model.createData()
        model, data = self._implicit_model, self._implicit_data
        base = self.model
        q, dq = self.q, self.dq
        for _ in range(substeps):
            slope = base.damping
            if self._has_coulomb:
                scaled = dq / self.coulomb_velocity
                slope = slope + base.friction / self.coulomb_velocity / np.cosh(scaled) ** 2
            model.armature = base.armature + h * slope
            total = self._generalized_force(q, dq, tau)
            dq = dq + h * pin.aba(model, data, q, dq, total)
            q = self._advance(q, dq, h)
        self.q, self.dq = q, dq


INTEGRATORS = ("rk4", "implicit-euler")


@dataclass(frozen=True, eq=False)
class Scenario:
    """One experiment: robot, controller settings, environment, task and timing.

    The run has an optional free-motion identification phase (joint-space exciting
    trajectory, law ``free_phase``), then the contact task: the tip follows ``path``
    (times relative to the task start) shifted along the normal by the force loop (19),
    with law ``task_phase``.

    Attributes:
        name: Registry name.
        description: One line for listings.
        robot: The robot as the controller knows it (its URDF model).
        gains: Controller gains.
        contact: The contact plane.
        desired_force: ``h_d`` [N].
        path: Nominal tip path of the contact task.
        task_duration: Duration of the contact task [s].
        force_gain: ``k_f`` of (19) [m/(N s)].
        max_shift: Anti-windup bound on the force-loop shift [m].
        wrench: Estimated components; default the robot's.
        plant_robot: The true robot simulated as the plant; default ``robot``.
        initial_parameters: ``π̂(0)``; default the URDF's parameters of ``robot``.
        free_motion: Exciting trajectory of the identification phase, or ``None``. It
            must keep the tip off the surface; a rest-to-rest joint move of
            ``approach_duration`` then brings the arm to the start of the contact path.
        approach_duration: Duration of that move [s].
        approach_clearance: The move passes through the pose ``approach_clearance`` [m]
            above the first path point (along ``−n``).
        settle_duration: Rest at the start of the contact path, still in free space and in
            ``free_phase``, before the task begins [s]: the estimates settle on the gravity
            load of the configuration where contact starts.
        free_phase: Law during the free-motion phase.
        approach_phase: Law during the approach move and the settling rest (default
            ``free_phase``). A slow, non-exciting move lets law (8) drift along poorly
            excited directions; ``Phase.FIXED`` freezes what the exciting motion found.
        task_phase: Law during the contact task.
        control_rate: Control frequency [Hz].
        physics_substeps: Plant integration steps per control period.
        integrator: Plant integrator, ``"rk4"`` or ``"implicit-euler"`` (see :class:`Plant`).
        initial_guess: IK starting guess for the first path point (selects the branch).
        ik_axes: Task axes of the exact position IK (default the robot's force axes).
        tool_orientation: Held tool orientation (3×3, world) for spatial arms: the
            reference then comes from closed-loop IK (:class:`~adaptive_interaction.reference.clik.
            ClosedLoopIK`) with the tool position tracked and this orientation held. ``None``
            (planar arms): exact position IK on ``ik_axes``.
        window: Length of the final window over which metrics are taken [s].
        encoder_resolution: Quantisation step of the measured ``q`` [rad] (0: none).
        position_noise: Standard deviation of Gaussian noise on the measured ``q`` [rad].
        velocity_noise: Standard deviation of Gaussian noise on the measured ``q̇`` [rad/s].
        seed: Seed of the measurement noise and of the faults (runs are reproducible).
        safeguards: Estimator safeguards of the controller (default none).
        faults: Faults injected into the run (:class:`~.faults.Faults`).
        contact_detection: Automatic phase switching from ``ĥ``
            (:class:`~.contact_detection.ContactDetection`): the task
            starts ``start_clearance`` above the surface in ``free_phase``, approaches,
            switches to ``task_phase`` on touch and back on loss of contact. ``None``: the
            task starts on the surface in ``task_phase``, as in the paper.
        observer_gain: Run a generalized-momentum observer
            (:class:`~.observer.MomentumObserver`, gain ``K_O`` [1/s])
            beside the controller, on the controller's model and measurements; it only
            estimates (logged as ``h_observer``). ``None``: no observer.
        excitation_window: Run an :class:`~adaptive_interaction.estimation.excitation.
            ExcitationMonitor` with this window [s] (logged as ``excitation`` and
            ``wrench_excitation``); ``None``: no monitor. With a free phase, a warning
            (:class:`~adaptive_interaction.errors.InsufficientExcitation`) is issued as the
            exciting motion ends if (12) has fewer excited combinations than are
            identifiable (base dimension + wrench components) or its smallest normalised
            eigenvalue is below ``min_excitation``.
        min_excitation: The threshold of that warning (normalised eigenvalue, in (0, 1]).
        parametrization: The controller's law for ``π̂``: ``"euclidean"`` (the paper's) or
            ``"log-cholesky"`` (physically consistent; see
            :class:`~adaptive_interaction.control.controller.AdaptiveInteractionController`).
    """

    name: str
    description: str
    robot: Robot
    gains: Gains
    contact: ContactPlane
    desired_force: float
    path: LinearPath
    task_duration: float
    force_gain: float
    max_shift: float = 0.02
    wrench: tuple[str, ...] | None = None
    plant_robot: Robot | None = None
    initial_parameters: FloatArray | None = None
    free_motion: JointTrajectory | None = None
    approach_duration: float = 2.0
    approach_clearance: float = 0.05
    settle_duration: float = 0.0
    free_phase: Phase = Phase.FREE
    approach_phase: Phase | None = None
    task_phase: Phase = Phase.CONTACT
    control_rate: float = 1000.0
    physics_substeps: int = 1
    integrator: str = "rk4"
    initial_guess: FloatArray | None = None
    ik_axes: tuple[int, ...] | None = None
    tool_orientation: FloatArray | None = None
    window: float = 1.0
    encoder_resolution: float = 0.0
    position_noise: float = 0.0
    velocity_noise: float = 0.0
    seed: int = 0
    safeguards: Safeguards | None = None
    faults: Faults = field(default_factory=Faults)
    contact_detection: ContactDetection | None = None
    observer_gain: float | None = None
    excitation_window: float | None = None
    min_excitation: float = 1e-8
    parametrization: str = "euclidean"

    def __post_init__(self) -> None:
        for name, kind in (
            ("robot", Robot),
            ("gains", Gains),
            ("contact", ContactPlane),
            ("path", LinearPath),
            ("faults", Faults),
            ("safeguards", (Safeguards, type(None))),
            ("contact_detection", (ContactDetection, type(None))),
        ):
            if not isinstance(getattr(self, name), kind):
                expected = kind[0] if isinstance(kind, tuple) else kind
                raise InvalidArgument(
                    name, f"a {expected.__name__}", type(getattr(self, name)).__name__
                )
        for name in ("free_phase", "task_phase"):
            object.__setattr__(self, name, Phase.parse(getattr(self, name), name))
        if self.approach_phase is not None:
            object.__setattr__(
                self, "approach_phase", Phase.parse(self.approach_phase, "approach_phase")
            )
        positive_scalar("force_gain", self.force_gain)
        positive_scalar("max_shift", self.max_shift)
        positive_scalar("approach_duration", self.approach_duration)
        positive_scalar("settle_duration", self.settle_duration, allow_zero=True)
        positive_scalar("approach_clearance", self.approach_clearance, allow_zero=True)
        if self.initial_guess is not None:
            object.__setattr__(
                self, "initial_guess", vector("initial_guess", self.initial_guess, self.robot.nq)
            )
        for name in ("encoder_resolution", "position_noise", "velocity_noise"):
            positive_scalar(name, getattr(self, name), allow_zero=True)
        if (self.encoder_resolution or self.position_noise) and self.robot.nq != self.robot.nv:
            raise InvalidArgument(
                "encoder_resolution",
                "no position noise on arms with continuous joints",
                self.robot.name,
            )
        if (
            isinstance(self.seed, bool)
            or not isinstance(self.seed, (int, np.integer))
            or self.seed < 0
        ):
            raise InvalidArgument("seed", "an integer >= 0", repr(self.seed))
        if self.observer_gain is not None:
            positive_scalar("observer_gain", self.observer_gain)
            if self.observer_gain / positive_scalar("control_rate", self.control_rate) > (
                MAX_GAIN_STEP
            ):
                raise InvalidArgument(
                    "observer_gain",
                    f"K_O · dt <= {MAX_GAIN_STEP:g} at {self.control_rate:g} Hz",
                    self.observer_gain,
                )
        if self.parametrization not in PARAMETRIZATIONS:
            raise InvalidArgument(
                "parametrization", f"one of {PARAMETRIZATIONS}", repr(self.parametrization)
            )
        if self.excitation_window is not None:
            positive_scalar("excitation_window", self.excitation_window)
        if not 0.0 < positive_scalar("min_excitation", self.min_excitation) <= 1.0:
            raise InvalidArgument("min_excitation", "a number in (0, 1]", self.min_excitation)
        positive_scalar("desired_force", self.desired_force, allow_zero=True)
        positive_scalar("task_duration", self.task_duration)
        positive_scalar("control_rate", self.control_rate)
        positive_scalar("window", self.window)
        if self.integrator not in INTEGRATORS:
            raise InvalidArgument("integrator", f"one of {INTEGRATORS}", repr(self.integrator))
        if not isinstance(self.physics_substeps, int) or self.physics_substeps < 1:
            raise InvalidArgument(
                "physics_substeps", "an integer >= 1", repr(self.physics_substeps)
            )

    @property
    def free_duration(self) -> float:
        """Duration of the free-motion phase [s] (0 without one)."""
        if self.free_motion is None:
            return 0.0
        return self.free_motion.duration + self.approach_duration + self.settle_duration

    @property
    def duration(self) -> float:
        """Total simulated time [s]."""
        return self.free_duration + self.task_duration

    @property
    def dt(self) -> float:
        """Control period [s]."""
        return 1.0 / self.control_rate

    @property
    def plant(self) -> Robot:
        """The robot simulated as the plant."""
        return self.robot if self.plant_robot is None else self.plant_robot

    def replace(self, **changes: object) -> Scenario:
        """A copy with some fields changed (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)  # type: ignore[arg-type]


@dataclass(frozen=True, eq=False)
class Log:
    """What a run recorded, one row per control step.

    Attributes:
        t: Time [s], (N,).
        q, dq: Measured joint position [rad] (N, nq) and velocity [rad/s] (N, nv).
        q_d, dq_d, ddq_d: Joint reference (N, nq), (N, nv), (N, nv).
        tau: Applied torque [N m] (N, nv).
        x, x_d: Tip position and its reference in the world [m] (N, 3).
        h, h_hat: True wrench on the environment at the step's state, and the estimate after
            the step's update, world-aligned [N, N m] (N, 6).
        phase: Controller phase per step, strings (N,).
        theta_hat: Parameter estimate ``π̂`` before the step (N, n_params).
        shift: Force-loop shift ``δx_n`` [m] (N,).
        in_contact: Whether the controller considers itself in contact (N,): the
            detector's state with contact detection, else whether the contact task runs.
        h_observer: The momentum observer's wrench estimate at the step's state (N, 6)
            (NaN without an observer).
        excitation: Windowed excitation of (12) after the step (N, 3): rank, smallest
            normalised eigenvalue, condition number (NaN without a monitor).
        wrench_excitation: The same for (18) (N, 3).
        metadata: Scenario name, parameter and wrench names, contact, desired force.
    """

    t: FloatArray
    q: FloatArray
    dq: FloatArray
    q_d: FloatArray
    dq_d: FloatArray
    ddq_d: FloatArray
    tau: FloatArray
    x: FloatArray
    x_d: FloatArray
    h: FloatArray
    h_hat: FloatArray
    phase: np.ndarray
    theta_hat: FloatArray
    shift: FloatArray
    in_contact: np.ndarray
    h_observer: FloatArray
    excitation: FloatArray
    wrench_excitation: FloatArray
    metadata: dict[str, object] = field(default_factory=dict)

    _ARRAYS = (
        "t",
        "q",
        "dq",
        "q_d",
        "dq_d",
        "ddq_d",
        "tau",
        "x",
        "x_d",
        "h",
        "h_hat",
        "phase",
        "theta_hat",
        "shift",
        "in_contact",
        "h_observer",
        "excitation",
        "wrench_excitation",
    )

    def save(self, path: str | Path) -> Path:
        """Write the log to a compressed ``.npz`` file; return its path."""
        path = Path(path)
        arrays = {name: getattr(self, name) for name in self._ARRAYS}
        np.savez_compressed(path, metadata=json.dumps(self.metadata), **arrays)
        return path if path.suffix == ".npz" else path.with_suffix(path.suffix + ".npz")

    @classmethod
    def load(cls, path: str | Path) -> Log:
        """Read a log written by :meth:`save`."""
        try:
            with np.load(Path(path), allow_pickle=False) as data:
                arrays = {name: np.array(data[name]) for name in cls._ARRAYS}
                metadata = json.loads(str(data["metadata"]))
        except (OSError, KeyError, ValueError) as error:
            raise InvalidArgument(
                "path", "a log written by Log.save", f"{path}: {error}"
            ) from error
        return cls(**arrays, metadata=metadata)

    def slice(self, mask: np.ndarray) -> Log:
        """The rows selected by a boolean ``mask`` (N,)."""
        arrays = {name: getattr(self, name)[mask] for name in self._ARRAYS}
        return Log(**arrays, metadata=self.metadata)


def build_controller(scenario: Scenario) -> AdaptiveInteractionController:
    """The controller a scenario runs (its regressor on the controller's robot model)."""
    regressor = Regressor(scenario.robot)
    return AdaptiveInteractionController(
        regressor,
        wrench=scenario.wrench,
        gains=scenario.gains,
        initial_parameters=scenario.initial_parameters,
        phase=_initial_phase(scenario),
        safeguards=scenario.safeguards,
        parametrization=scenario.parametrization,
    )


def _initial_phase(scenario: Scenario) -> Phase:
    if scenario.free_motion is not None:
        return scenario.free_phase
    if scenario.contact_detection is not None:
        return scenario.contact_detection.free_phase
    return scenario.task_phase


def task_start_configuration(
    scenario: Scenario, ik: InverseKinematics | ClosedLoopIK
) -> FloatArray:
    """Joint configuration at the first point of the contact path."""
    guess = (
        scenario.robot.reference_posture
        if scenario.initial_guess is None
        else scenario.initial_guess
    )
    start = scenario.path.start
    if scenario.contact_detection is not None:
        start = start - scenario.contact_detection.start_clearance * scenario.contact.normal
    return ik.solve(np.asarray(guess, dtype=float), start, 0.0)


class _Sensor:
    """What the controller measures: the plant state, quantised and with seeded noise."""

    def __init__(self, scenario: Scenario) -> None:
        self.resolution = scenario.encoder_resolution
        self.position_noise = scenario.position_noise
        self.velocity_noise = scenario.velocity_noise
        self.rng = np.random.default_rng(scenario.seed)
        self.ideal = not (self.resolution or self.position_noise or self.velocity_noise)

    def measure(self, q: FloatArray, dq: FloatArray) -> tuple[FloatArray, FloatArray]:
        if self.ideal:
            return q, dq
        if self.position_noise:
            q = q + self.rng.normal(0.0, self.position_noise, q.shape)
        if self.resolution:
            q = np.round(q / self.resolution) * self.resolution
        if self.velocity_noise:
            dq = dq + self.rng.normal(0.0, self.velocity_noise, dq.shape)
        return q, dq


class _Disturbances:
    """The faults of a scenario that act on the loop: delay, jitter, surface, payload."""

    def __init__(self, scenario: Scenario, plant: Plant) -> None:
        faults = scenario.faults
        self.faults = faults
        self.rng = np.random.default_rng([scenario.seed, 1])
        self.history: deque[tuple[FloatArray, FloatArray]] = deque(
            maxlen=faults.measurement_delay + 1
        )
        self.nominal_contact = plant.contact
        step = faults.surface_step
        self.retracted_contact = None
        if step is not None and plant.contact is not None:
            contact = plant.contact
            self.retracted_contact = ContactPlane(
                contact.normal, contact.point + step.depth * contact.normal, contact.stiffness
            )
        self.loaded = False
        self.scenario = scenario

    def period(self, dt: float) -> float:
        """This control period [s]."""
        jitter = self.faults.rate_jitter
        return dt if jitter == 0.0 else dt * (1.0 + jitter * float(self.rng.uniform(-1, 1)))

    def plant_at(self, t: float, plant: Plant) -> Plant:
        """The plant at time ``t``: the surface position and the payload."""
        faults = self.faults
        if faults.surface_step is not None:
            retracted = faults.surface_step.active(t)
            plant.contact = self.retracted_contact if retracted else self.nominal_contact
        change = faults.payload_change
        if change is not None and not self.loaded and t >= change.time:
            loaded = Plant(
                self.scenario.plant.with_payload(change.mass),
                plant.contact,
                integrator=plant.integrator,
                torque_saturation=plant.torque_limit is not None,
            )
            loaded.reset(plant.q, plant.dq)
            self.loaded = True
            return loaded
        return plant

    def delayed(self, q: FloatArray, dq: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The measurement ``measurement_delay`` periods old (the oldest kept at start)."""
        if self.faults.measurement_delay == 0:
            return q, dq
        self.history.append((q.copy(), dq.copy()))
        return self.history[0]


def _warn_if_weak(
    monitor: ExcitationMonitor, scenario: Scenario, ctrl: AdaptiveInteractionController
) -> None:
    """Warn if the free phase excited fewer combinations than are identifiable (the base
    dimension plus the wrench components) or the weakest of them below ``min_excitation``."""
    from ..dynamics.base_parameters import BaseParameters

    report = monitor.regressor
    if report is None:
        return
    regressor = ctrl.regressor
    identifiable = (
        regressor.n_params if regressor.base is not None else BaseParameters.of(regressor).n_base
    ) + len(ctrl.wrench_indices)
    if report.rank < identifiable or report.smallest < scenario.min_excitation:
        warnings.warn(
            InsufficientExcitation(
                f"{scenario.name}: the free phase ends with weak excitation (eq. 12): "
                f"{report.rank} of {identifiable} identifiable combinations excited, smallest "
                f"normalised eigenvalue {report.smallest:.3g} (threshold "
                f"{scenario.min_excitation:g}); the identified parameters may not have "
                "converged: lengthen or enrich the motion"
            ),
            stacklevel=3,
        )


def _check_normal_is_estimated(wrench: tuple[str, ...], normal: FloatArray) -> None:
    """The force loop (19) regulates ``n·ĥ``: the estimated forces must span ``n``."""
    axes = [i for i, name in enumerate(("fx", "fy", "fz")) if name in wrench]
    if float(np.linalg.norm(normal[axes])) < 1.0 - 1e-9:
        raise NotObservable(
            f"wrench: the estimated components {list(wrench)} do not contain the contact "
            f"normal {normal.tolist()}: the force loop would regulate a force it cannot see"
        )


def build_tracker(scenario: Scenario) -> InverseKinematics | ClosedLoopIK:
    """The inverse kinematics a scenario uses (exact position IK, or CLIK with orientation)."""
    if scenario.tool_orientation is None:
        return InverseKinematics(scenario.robot, scenario.ik_axes)
    return ClosedLoopIK(scenario.robot, scenario.tool_orientation, posture=scenario.initial_guess)


def simulate(
    scenario: Scenario,
    progress: ProgressCallback | None = None,
    controller: AdaptiveInteractionController | None = None,
    monitor: StepMonitor | None = None,
) -> Log:
    """Run a scenario in closed loop and record it.

    Args:
        scenario: The experiment.
        progress: Called as ``progress(done, total)`` every 100 control steps.
        controller: A controller to use instead of :func:`build_controller`'s (e.g. one
            with custom initial estimates); it is reset first.
        monitor: Called every control step with ``(t, q, h, ĥ, phase)``; see
            :func:`adaptive_interaction.analysis.viz.live_monitor`.

    Returns:
        The :class:`Log` of the run (one row per control step).
    """
    if not isinstance(scenario, Scenario):
        raise InvalidArgument(
            "scenario", "an adaptive_interaction Scenario", type(scenario).__name__
        )
    ctrl = build_controller(scenario) if controller is None else controller
    ctrl.reset()
    ctrl.phase = _initial_phase(scenario)
    ik = build_tracker(scenario)
    loop = ForceLoop(
        scenario.contact.normal, scenario.desired_force, scenario.force_gain, scenario.max_shift
    )
    faults = scenario.faults
    true_contact = (
        scenario.contact
        if faults.stiffness_factor == 1.0
        else ContactPlane(
            scenario.contact.normal,
            scenario.contact.point,
            scenario.contact.stiffness * faults.stiffness_factor,
        )
    )
    plant = Plant(
        scenario.plant,
        true_contact,
        integrator=scenario.integrator,
        torque_saturation=faults.torque_saturation,
    )
    q_task = task_start_configuration(scenario, ik)
    ctrl.check_observability(q_task)
    _check_normal_is_estimated(ctrl.wrench, scenario.contact.normal)
    free = scenario.free_motion
    approach = None
    if free is not None:
        q0 = free.posture.copy()
        # Approach through a pre-contact pose (``approach_clearance`` off the surface) so
        # the joint-space interpolation cannot cut through the surface.
        pre_contact = ik.solve(
            q_task, scenario.path.start - scenario.approach_clearance * scenario.contact.normal
        )
        approach = RestToRestTour(
            np.array([free.final_posture, pre_contact, q_task]),
            move_duration=0.5 * scenario.approach_duration,
            dwell=0.0,
            model=None if scenario.robot.nq == scenario.robot.nv else scenario.robot.model,
        )
    else:
        q0 = q_task
    plant.reset(q0)

    dt = scenario.dt
    n_steps = round(scenario.duration / dt)
    nq, nv, p = scenario.robot.nq, scenario.robot.nv, ctrl.n_params
    t_log = np.zeros(n_steps)
    log = {
        "q": np.zeros((n_steps, nq)),
        "dq": np.zeros((n_steps, nv)),
        "q_d": np.zeros((n_steps, nq)),
        "dq_d": np.zeros((n_steps, nv)),
        "ddq_d": np.zeros((n_steps, nv)),
        "tau": np.zeros((n_steps, nv)),
        "x": np.zeros((n_steps, 3)),
        "x_d": np.zeros((n_steps, 3)),
        "h": np.zeros((n_steps, 6)),
        "h_hat": np.zeros((n_steps, 6)),
        "theta_hat": np.zeros((n_steps, p)),
        "shift": np.zeros(n_steps),
        "in_contact": np.zeros(n_steps, dtype=bool),
        "h_observer": np.full((n_steps, 6), np.nan),
        "excitation": np.full((n_steps, 3), np.nan),
        "wrench_excitation": np.full((n_steps, 3), np.nan),
    }
    phases = np.empty(n_steps, dtype=f"<U{max(len(p.value) for p in Phase)}")
    normal = scenario.contact.normal
    free_duration = scenario.free_duration
    free_steps = round(free_duration / dt)
    task_phase = scenario.task_phase
    approach_phase = (
        scenario.free_phase if scenario.approach_phase is None else scenario.approach_phase
    )
    detection = scenario.contact_detection
    detector = None if detection is None else ContactDetector(normal, detection)
    settings = detector.settings if detector is not None else None
    observer = (
        None
        if scenario.observer_gain is None
        else MomentumObserver(scenario.robot, scenario.observer_gain, wrench=ctrl.wrench)
    )
    previous_tau, previous_dt = np.zeros(nv), dt
    excitation = (
        None
        if scenario.excitation_window is None
        else ExcitationMonitor(
            ctrl.n_params + len(ctrl.wrench_indices),
            len(ctrl.wrench_indices),
            scenario.excitation_window,
            # An eigenvalue report costs ~(p + r)³: one every p + r steps keeps it at a few
            # µs per step on a 7-DOF arm (80 parameters).
            every=max(20, ctrl.n_params + len(ctrl.wrench_indices)),
        )
    )
    approaching = taring_done = False
    sensor = _Sensor(scenario)
    disturbances = _Disturbances(scenario, plant)
    q_d = q0.copy()
    dq_d = np.zeros(nv)
    ddq_d = np.zeros(nv)
    h_true = np.zeros(6)
    t = task_start = 0.0
    for k in range(n_steps):
        step_dt = disturbances.period(dt)
        plant = disturbances.plant_at(t, plant)
        q, dq = plant.q, plant.dq
        if k < free_steps and free is not None and approach is not None:
            if t < free.duration:
                q_d, dq_d, ddq_d = free.sample(t)
            else:
                if not approaching:
                    ctrl.phase = approach_phase
                    approaching = True
                    if excitation is not None:  # the identification motion is over
                        _warn_if_weak(excitation, scenario, ctrl)
                q_d, dq_d, ddq_d = approach.sample(t - free.duration)
            x_d = ik.tip_position(q_d)
            shift = 0.0
        else:
            if k == free_steps:
                task_start = t
                ctrl.phase = task_phase if detection is None else detection.free_phase
                loop.reset(0.0 if detection is None else -detection.start_clearance)
                if detector is not None:
                    detector.reset()
                if isinstance(ik, ClosedLoopIK):
                    ik.reset(q_task)
            tau_k = t - task_start
            if detector is None or settings is None:
                shift = loop.update(ctrl.h_hat, ctrl.h_hat_rate, step_dt) if k > free_steps else 0.0
            elif k == free_steps or tau_k < settings.tare_time:
                shift = loop.shift  # tare: hold still while ĥ settles on the model's bias
                tau_k = 0.0
            else:
                if not taring_done:
                    detector.tare(ctrl.h_hat)
                    taring_done = True
                tau_k -= settings.tare_time
                was_in_contact = detector.in_contact
                if detector.update(ctrl.h_hat, step_dt) != was_in_contact:
                    ctrl.phase = task_phase if detector.in_contact else settings.free_phase
                shift = (
                    loop.update(detector.tared(ctrl.h_hat), ctrl.h_hat_rate, step_dt)
                    if detector.in_contact
                    else loop.approach(settings.approach_speed, step_dt)
                )
            position, velocity, acceleration = scenario.path.sample(tau_k)
            x_d = position + shift * normal
            velocity = velocity + loop.shift_rate * normal
            acceleration = acceleration + loop.shift_acceleration * normal
            if isinstance(ik, ClosedLoopIK):
                q_d, dq_d, ddq_d = ik.track(x_d, velocity, acceleration, step_dt, t)
            else:
                guess = q_d + dq_d * step_dt + (0.5 * step_dt * step_dt) * ddq_d
                q_d, dq_d, ddq_d = ik.joint_reference(guess, x_d, velocity, acceleration, t)
        log["theta_hat"][k] = ctrl.theta_hat
        q_measured, dq_measured = disturbances.delayed(*sensor.measure(q, dq))
        tau = ctrl.step(q_measured, dq_measured, q_d, dq_d, ddq_d, step_dt)
        if observer is not None:
            if k == 0:
                observer.reset(q_measured, dq_measured)
            else:
                observer.update(q_measured, dq_measured, previous_tau, previous_dt)
            log["h_observer"][k] = observer.h_hat
            previous_tau[:], previous_dt = tau, step_dt
        if excitation is not None:
            excitation.update(
                ctrl.last_regressor_transposed, ctrl.wrench_jacobian(q_measured), step_dt
            )
            for key, report in (
                ("excitation", excitation.regressor),
                ("wrench_excitation", excitation.wrench),
            ):
                assert report is not None
                log[key][k] = (report.rank, report.smallest, report.condition)
        plant.contact_wrench(q, h_true)
        t_log[k] = t
        log["q"][k], log["dq"][k] = q, dq
        log["q_d"][k], log["dq_d"][k], log["ddq_d"][k] = q_d, dq_d, ddq_d
        log["tau"][k] = tau
        log["x"][k] = plant.data.oMf[plant.robot.tip_frame_id].translation
        log["x_d"][k] = x_d
        log["h"][k] = h_true
        log["h_hat"][k] = ctrl.h_hat
        log["shift"][k] = shift
        log["in_contact"][k] = k >= free_steps if detector is None else detector.in_contact
        phases[k] = ctrl.phase.value
        if monitor is not None:
            monitor(t, q, h_true, log["h_hat"][k], phases[k])
        plant.step(tau, step_dt, scenario.physics_substeps)
        t += step_dt
        if progress is not None and (k % 100 == 99 or k == n_steps - 1):
            progress(k + 1, n_steps)
        if not (
            math.isfinite(float(plant.q @ plant.q)) and math.isfinite(float(plant.dq @ plant.dq))
        ):
            raise SimulationDiverged(
                f"simulate: the plant state became non-finite at t = {t:.4f} s"
            )
    metadata: dict[str, object] = {
        "scenario": scenario.name,
        "robot": scenario.robot.name,
        "parameter_names": list(ctrl.regressor.parameter_names),
        "wrench": list(ctrl.wrench),
        "contact_normal": scenario.contact.normal.tolist(),
        "contact_point": scenario.contact.point.tolist(),
        "contact_stiffness": scenario.contact.stiffness,
        "desired_force": scenario.desired_force,
        "free_duration": free_duration,
        "dt": dt,
        "window": scenario.window,
        "tare": [] if detector is None else detector.bias.tolist(),
    }
    return Log(t=t_log, phase=phases, metadata=metadata, **log)
