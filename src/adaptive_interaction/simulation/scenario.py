"""A :class:`Scenario`: one experiment, everything a run needs, validated once."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from .._validation import FloatArray, integer, positive_scalar, vector
from ..control import PARAMETRIZATIONS, ContactDetection, Gains, Phase, Safeguards
from ..errors import InvalidArgument
from ..estimation import MAX_GAIN_STEP
from ..reference import JointTrajectory, LinearPath
from ..robot import Robot
from .faults import Faults
from .plant import INTEGRATORS
from .surfaces import ContactPlane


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
        integrator: Plant integrator, ``"rk4"`` or ``"implicit-euler"`` (see
            :class:`~.plant.PinocchioPlant`).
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
        integer("seed", self.seed, minimum=0)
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
        integer("physics_substeps", self.physics_substeps, minimum=1)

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
        """A copy with some fields changed (``dataclasses.replace``).

        Raises:
            InvalidArgument: A name that is not a field of :class:`Scenario`.
        """
        known = {f.name for f in dataclasses.fields(self)}
        unknown = sorted(set(changes) - known)
        if unknown:
            raise InvalidArgument("replace", f"fields of Scenario ({sorted(known)})", unknown)
        return dataclasses.replace(self, **changes)  # type: ignore[arg-type]
