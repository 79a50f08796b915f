"""The named parts of a :class:`~.scenario.Scenario`, each validated where it is defined.

* :class:`ContactTask`: the surface, the path, the force set point and the loop (19);
* :class:`Identification`: the optional free-motion phase before the task;
* :class:`Estimation`: what the controller estimates and how (and the estimators beside it);
* :class:`Sensing`: the measurement (quantisation, noise);
* :class:`Physics`: the simulated plant and the control rate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validation import FloatArray, check_type, integer, positive_scalar
from ..control import PARAMETRIZATIONS, NormalEstimation, Phase, Safeguards
from ..dynamics.wrench import WrenchSelection
from ..errors import InvalidArgument
from ..estimation.drive_gains import DEFAULT_TORQUE_ACCURACY
from ..reference import JointTrajectory, LinearPath
from ..reference.clik import HELD
from ..robot import Robot
from .plant import INTEGRATORS
from .surfaces import Surface

#: The plant engines a scenario can run on.
PLANTS = ("pinocchio", "mujoco")


@dataclass(frozen=True)
class ContactTask:
    """The contact task: the tip follows ``path`` shifted along the normal by (19).

    Attributes:
        contact: The true contact surface (eqs. 5–6; a :class:`~.surfaces.Surface`: a
            plane, a sphere, a cylinder).
        desired_force: ``h_d`` [N], >= 0.
        path: Nominal tip path (times relative to the task start).
        task_duration: Duration of the contact task [s].
        force_gain: ``k_f`` of (19) [m/(N s)].
        max_shift: Anti-windup bound on the force-loop shift [m].
        task_phase: Law during the contact task.
        initial_guess: IK starting guess for the first path point (selects the branch).
        ik_axes: Task axes of the exact position IK (default the robot's force axes); with
            ``held_orientation="none"``, the position axes CLIK tracks (default all three;
            a redundant planar arm's two).
        tool_orientation: Held tool orientation (3×3, world) for spatial arms: the
            reference then comes from closed-loop IK
            (:class:`~adaptive_interaction.reference.ClosedLoopIK`) with the tool position
            tracked and this orientation held. ``None`` (planar arms): exact position IK.
        held_orientation: What CLIK holds of ``tool_orientation``: ``"full"``, ``"axis"``
            (the direction of tool axis ``tool_axis``; 5-DOF arms) or ``"none"`` (3- and
            4-DOF spatial arms); see :class:`~adaptive_interaction.reference.ClosedLoopIK`.
        tool_axis: The tool frame's axis (0, 1, 2) that ``held_orientation="axis"`` holds.
        window: Length of the final window over which metrics are taken [s].
        surface_friction: Coulomb coefficient ``μ`` of the true surface (the plant's; the
            controller is not told): a regularised law on the built-in plant
            (:class:`~.surfaces.ContactPlane`), MuJoCo's elliptic cone on MuJoCo's.
        force_rate_gain: ``k_v`` [m/N], damping of the force loop on the estimated force
            rate (:class:`~adaptive_interaction.control.ForceLoop`): bounds the loop's
            pole at ``force_gain / force_rate_gain`` on any surface. 0: the paper's (19).
        normal_estimation: Estimate the contact normal online
            (:class:`~adaptive_interaction.control.NormalEstimation`, its ``prior`` the
            controller's initial ``n̂``): the force loop (19) acts along ``n̂`` and the path
            is projected on the estimated tangent plane
            (:class:`~adaptive_interaction.reference.TangentPlanePath`). ``None`` (the
            default): the controller is given the surface's (nominal) ``normal``, as in
            the paper.
    """

    contact: Surface
    desired_force: float
    path: LinearPath
    task_duration: float
    force_gain: float
    max_shift: float = 0.02
    task_phase: Phase = Phase.CONTACT
    initial_guess: FloatArray | None = None
    ik_axes: tuple[int, ...] | None = None
    tool_orientation: FloatArray | None = None
    held_orientation: str = "full"
    tool_axis: int = 2
    window: float = 1.0
    surface_friction: float = 0.0
    force_rate_gain: float = 0.0
    normal_estimation: NormalEstimation | None = None

    def __post_init__(self) -> None:
        check_type("contact", self.contact, Surface)
        check_type("normal_estimation", self.normal_estimation, (NormalEstimation, type(None)))
        check_type("path", self.path, LinearPath)
        if self.tool_orientation is not None:
            rotation = np.asarray(self.tool_orientation, dtype=float)
            if rotation.shape != (3, 3) or not np.allclose(rotation @ rotation.T, np.eye(3)):
                raise InvalidArgument("tool_orientation", "a 3×3 rotation matrix", rotation)
        if self.held_orientation not in HELD:
            raise InvalidArgument("held_orientation", f"one of {HELD}", repr(self.held_orientation))
        if isinstance(self.tool_axis, bool) or self.tool_axis not in (0, 1, 2):
            raise InvalidArgument("tool_axis", "a tool frame axis 0, 1 or 2", repr(self.tool_axis))
        object.__setattr__(self, "task_phase", Phase.parse(self.task_phase, "task_phase"))
        positive_scalar("desired_force", self.desired_force, allow_zero=True)
        positive_scalar("force_rate_gain", self.force_rate_gain, allow_zero=True)
        positive_scalar("surface_friction", self.surface_friction, allow_zero=True)
        for name in ("task_duration", "force_gain", "max_shift", "window"):
            positive_scalar(name, getattr(self, name))
        self._check_prior()

    def _check_prior(self) -> None:
        """The prior of ``n̂`` must point into the surface where the path starts, as every
        normal here does: one pointing out of it (the other usual convention) made the
        force loop (19) push along ``−n`` and press 36× the set point, and the estimate,
        gated by its tilt from the prior, never corrected it."""
        if self.normal_estimation is None:
            return
        prior = self.normal_estimation.prior
        true = self.contact.normal_at(self.path.start)
        if not float(prior @ true) > 0.0:
            raise InvalidArgument(
                "normal_estimation.prior",
                "a direction into the surface (the normal convention here: n points into "
                f"it; at the path's start n = {np.round(true, 3).tolist()})",
                np.round(prior, 3).tolist(),
            )

    @property
    def known_normal(self) -> FloatArray:
        """The normal the controller starts from: the estimate's prior, else the
        surface's (nominal) normal (3,)."""
        estimation = self.normal_estimation
        return self.contact.normal if estimation is None else estimation.prior


@dataclass(frozen=True)
class Identification:
    """The optional free-motion phase: an exciting trajectory, then the approach.

    Attributes:
        free_motion: Exciting trajectory of the identification phase, or ``None`` (no
            free phase). It must keep the tip off the surface; a rest-to-rest joint move of
            ``approach_duration`` then brings the arm to the start of the contact path.
        approach_duration: Duration of that move [s].
        approach_clearance: The move passes through the pose ``approach_clearance`` [m]
            above the first path point (along ``−n``).
        settle_duration: Rest at the start of the contact path, still in free space and in
            ``free_phase``, before the task begins [s]: the estimates settle on the gravity
            load of the configuration where contact starts.
        free_phase: Law during the free-motion phase.
        approach_phase: Law during the approach move and the settling rest (default
            ``Phase.FIXED`` with ``batch_fit``, else ``free_phase``). A slow, non-exciting
            move lets law (8) drift along poorly excited directions, and with a noisy
            velocity it drifts everywhere (law (8)'s ``Yᵀ σ`` correlates the noise in
            ``Y`` with the noise in ``σ``); ``Phase.FIXED`` keeps what the motion found.
        batch_fit: As the exciting motion ends, replace ``π̂`` by the physically
            consistent least-squares fit of the motion's measured ``(q, q̇)`` and applied
            ``τ``, zero-phase filtered
            (:func:`~adaptive_interaction.estimation.identification_samples`), if it
            predicts held-out torque better than the current ``π̂``
            (:func:`~adaptive_interaction.estimation.guarded_identification`), computed
            in the loop from the run's own data. Its covariance sets the model bound of
            the estimate in contact (``log.h_model_bound``).
    """

    free_motion: JointTrajectory | None = None
    approach_duration: float = 2.0
    approach_clearance: float = 0.05
    settle_duration: float = 0.0
    free_phase: Phase = Phase.FREE
    approach_phase: Phase | None = None
    batch_fit: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "free_phase", Phase.parse(self.free_phase, "free_phase"))
        if not isinstance(self.batch_fit, bool):
            raise InvalidArgument("batch_fit", "True or False", repr(self.batch_fit))
        if self.approach_phase is not None:
            phase = Phase.parse(self.approach_phase, "approach_phase")
            object.__setattr__(self, "approach_phase", phase)
        positive_scalar("approach_duration", self.approach_duration)
        positive_scalar("settle_duration", self.settle_duration, allow_zero=True)
        positive_scalar("approach_clearance", self.approach_clearance, allow_zero=True)

    @property
    def duration(self) -> float:
        """Duration of the free-motion phase [s] (0 without one)."""
        if self.free_motion is None:
            return 0.0
        return self.free_motion.duration + self.approach_duration + self.settle_duration


@dataclass(frozen=True)
class Estimation:
    """What the controller estimates and how, and the estimators that run beside it.

    Attributes:
        wrench: Estimated components; default the robot's.
        initial_parameters: ``π̂(0)``; default the URDF's parameters of the robot.
        parametrization: The controller's law for ``π̂``: ``"euclidean"`` (the paper's) or
            ``"log-cholesky"`` (physically consistent).
        log_cholesky_relinearization: The log-Cholesky law's gain linearised again where
            a body's log-mass has moved this much (> 0); ``None``: fixed at ``π̂(0)``.
        safeguards: Estimator safeguards of the controller (default none).
        observer_gain: Run a generalized-momentum observer (gain ``K_O`` [1/s]) beside the
            controller, logged as ``h_observer``; ``None``: no observer.
        excitation_window: Run an excitation monitor with this window [s] (logged as
            ``excitation`` and ``wrench_excitation``, with a warning as the exciting motion
            ends if it excited too little); ``None``: no monitor.
        min_excitation: The threshold of that warning (normalised eigenvalue, in (0, 1]).
        model_uncertainty: How well the initial parameters are known: the relative
            standard deviation of each body's inertial parameters (one common factor per
            body, as a density error scales its mass and moments together; 0.01: 1 %),
            >= 0. It sets the model bound of the estimate (``log.h_model_bound``) while no
            identification has replaced ``π̂``; 0 (the default) states an exact model, as
            the paper's experiment assumes.
        torque_accuracy: How well the drives deliver the torque commanded: the relative
            standard deviation of each joint's torque, >= 0 (default
            ``DEFAULT_TORQUE_ACCURACY``). It widens the model bound
            (``log.h_model_bound``) by what the drives' errors hide, sets when the run
            warns that the set point is below what can be sensed
            (:class:`~adaptive_interaction.errors.InfeasibleForce`), and with
            ``batch_fit`` makes the fit identify the drives' gains with the parameters
            (:mod:`~adaptive_interaction.estimation.drive_gains`); 0 states exact drives.
    """

    wrench: tuple[str, ...] | None = None
    initial_parameters: FloatArray | None = None
    parametrization: str = "euclidean"
    log_cholesky_relinearization: float | None = None
    safeguards: Safeguards | None = None
    observer_gain: float | None = None
    excitation_window: float | None = None
    min_excitation: float = 1e-8
    model_uncertainty: float = 0.0
    torque_accuracy: float = DEFAULT_TORQUE_ACCURACY

    def __post_init__(self) -> None:
        check_type("safeguards", self.safeguards, (Safeguards, type(None)))
        positive_scalar("model_uncertainty", self.model_uncertainty, allow_zero=True)
        positive_scalar("torque_accuracy", self.torque_accuracy, allow_zero=True)
        if self.wrench is not None:
            object.__setattr__(self, "wrench", WrenchSelection(self.wrench).names)
        if self.parametrization not in PARAMETRIZATIONS:
            raise InvalidArgument(
                "parametrization", f"one of {PARAMETRIZATIONS}", repr(self.parametrization)
            )
        for name in ("observer_gain", "excitation_window", "log_cholesky_relinearization"):
            if getattr(self, name) is not None:
                positive_scalar(name, getattr(self, name))
        if not 0.0 < positive_scalar("min_excitation", self.min_excitation) <= 1.0:
            raise InvalidArgument("min_excitation", "a number in (0, 1]", self.min_excitation)


@dataclass(frozen=True)
class Sensing:
    """The measurement the controller gets (seeded by the scenario's ``seed``).

    Attributes:
        encoder_resolution: Quantisation step of the measured ``q`` [rad] (0: none).
        position_noise: Standard deviation of Gaussian noise on the measured ``q`` [rad].
        velocity_noise: Standard deviation of Gaussian noise on the measured ``q̇`` [rad/s].
    """

    encoder_resolution: float = 0.0
    position_noise: float = 0.0
    velocity_noise: float = 0.0

    def __post_init__(self) -> None:
        for name in ("encoder_resolution", "position_noise", "velocity_noise"):
            positive_scalar(name, getattr(self, name), allow_zero=True)


@dataclass(frozen=True)
class Physics:
    """The simulated plant and the control rate.

    Attributes:
        plant_robot: The true robot simulated as the plant; default the scenario's robot.
        control_rate: Control frequency [Hz].
        physics_substeps: Plant integration steps per control period.
        integrator: Plant integrator, ``"rk4"`` or ``"implicit-euler"`` (see
            :class:`~.plant.PinocchioPlant`; on MuJoCo, its RK4 and ``implicitfast``).
        plant: The engine: ``"pinocchio"`` (the built-in :class:`~.plant.PinocchioPlant`)
            or ``"mujoco"`` (:class:`~.mujoco.MujocoPlant`, the optional extra
            ``[mujoco]``: the same URDF compiled by MuJoCo, its soft contact and its dry
            joint friction).
    """

    plant_robot: Robot | None = None
    control_rate: float = 1000.0
    physics_substeps: int = 1
    integrator: str = "rk4"
    plant: str = "pinocchio"

    def __post_init__(self) -> None:
        check_type("plant_robot", self.plant_robot, (Robot, type(None)))
        positive_scalar("control_rate", self.control_rate)
        integer("physics_substeps", self.physics_substeps, minimum=1)
        if self.integrator not in INTEGRATORS:
            raise InvalidArgument("integrator", f"one of {INTEGRATORS}", repr(self.integrator))
        if self.plant not in PLANTS:
            raise InvalidArgument("plant", f"one of {PLANTS}", repr(self.plant))
