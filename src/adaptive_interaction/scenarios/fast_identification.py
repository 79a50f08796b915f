"""The registered two-phase scenarios identify in 15 s; any arm's task can do the same.

:func:`fast_identification` takes a two-phase scenario built on a random exciting motion
(:func:`~.paper.paper_identification_random`,
:func:`~.table_identification.table_identification_scenario`) and replaces its
identification motion by the cached optimal one (:mod:`.excitation_cache`: 15 s, Fourier
coefficients minimising the condition number of the normalised base information matrix
under the joint, torque and surface limits) and its law by the log-Cholesky one
(``parametrization="log-cholesky"``: ``π̂`` physical at every step), with ``K_π`` from the
information matrix of the new motion and one regularisation for every arm
(:data:`IDENTIFICATION_REGULARIZATION`, no per-arm value). As the motion ends, ``π̂`` is
replaced by the physically consistent least-squares fit of the run's own free-motion data
(``batch_fit``). Law (8) alone gets the held-out
torque error 6–58× below the URDF's in 15 s (xArm7 5.8×, Panda 22×, paper arm 58×). The
fit on the same data gets it 240–2e5× below (docs/estimation.md).

``paper-adaptive`` and ``<arm>-table-adaptive`` are registered this way; the random-motion
scenarios they start from (60–120 s of motion) are not registered and stay available for
comparisons. :func:`identification_first` does the same for any contact task on any arm (a
user's, from :func:`~.any_arm.arm_task`), designing its optimal motion on the spot.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import check_type, positive_scalar, vector
from ..control import Gains, Phase, Safeguards, adaptation_gain
from ..control.laws import LOG_CHOLESKY_RELINEARIZATION
from ..dynamics.information import information_matrix
from ..dynamics.regressor import Regressor
from ..errors import InvalidArgument, UnreachableTarget
from ..reference import ExcitationLimits, ExcitingTrajectory
from ..robot import Robot
from ..robot.model import limited_coordinates
from ..simulation import Scenario
from ..simulation.build import build_tracker
from ..simulation.friction_stiffness import accurate_integrator
from ..simulation.surfaces import ContactPlane
from .excitation_cache import OPTIMAL_HARMONICS, cached_trajectory
from .motion_cache import designed_motion
from .reach import arm_reach

#: Samples of the motion for the information matrix of ``K_π``.
GAIN_SAMPLES = 3000
#: The relative floor on the normalised information matrix in ``K_π``
#: (:func:`~adaptive_interaction.control.adaptation_gain`), one value for every arm. On the
#: paper arm 3e-2 did better than the gain's default 1e-4: held-out error 926× against 695×
#: smaller, 58× against 42× by law (8) alone.
IDENTIFICATION_REGULARIZATION = 3e-2


def fast_identification(
    base: Scenario,
    name: str,
    description: str,
    rate: float,
    weighted: bool = False,
) -> Scenario:
    """``base`` with the cached 15 s optimal motion of ``name`` and the log-Cholesky law.

    Args:
        base: A two-phase scenario (a free identification motion, then the task).
        name: The registered name: the cache key (:data:`.excitation_cache.CACHED_SCENARIOS`)
            and the returned scenario's name.
        description: The returned scenario's one-line description.
        rate: ``K_π = M / rate`` (:func:`~adaptive_interaction.control.adaptation_gain`,
            regularised by :data:`IDENTIFICATION_REGULARIZATION`).
        weighted: Weight the information matrix by ``(K_D + F)⁻¹`` (as
            :func:`~.table_identification.table_identification_scenario` does).
    """
    robot = base.robot
    free = cached_trajectory(name, None if robot.nq == robot.nv else robot.model)
    return _identifying(base, free, rate, weighted).replace(name=name, description=description)


def tracking_weights(gains: Gains, robot: Robot) -> np.ndarray:
    """``(K_D + F)⁻¹`` per joint, shape (nv,) [1/(N m s)]: law (8)'s tracking error settles
    at ``σ ≈ −(K_D + F)⁻¹ Y π̃``, so the information matrix weighted by it sets the speed of
    each excited direction."""
    return 1.0 / (np.broadcast_to(gains.k_d, (robot.nv,)) + robot.model.damping)


def _identifying(base: Scenario, free: ExcitingTrajectory, rate: float, weighted: bool) -> Scenario:
    """``base`` identifying along ``free`` with the log-Cholesky law and the fit."""
    robot = base.robot
    samples = [free.sample(t) for t in np.linspace(0.0, free.duration, GAIN_SAMPLES)]
    weights = tracking_weights(base.gains, robot) if weighted else None
    information = information_matrix(Regressor(robot), samples, weights)
    k_pi = adaptation_gain(information, rate, IDENTIFICATION_REGULARIZATION)
    gains = base.gains
    # The URDF-sized parameter box and the drives' effort limits, as a cell would run:
    # under encoder noise law (8) drifts (the noise in Y correlates with the noise in σ),
    # and on the xArm7 it diverged at t ≈ 7.9 s from 3e-4 rad/s on without the box.
    safeguards = Safeguards.recommended(
        Regressor(robot), max_force=10.0 * base.task.desired_force + 10.0
    )
    return base.replace(
        free_motion=free,
        parametrization="log-cholesky",
        batch_fit=True,
        safeguards=safeguards,
        initial_parameters=safeguards.in_box(
            Regressor(robot).true_parameters()
            if base.estimation.initial_parameters is None
            else base.estimation.initial_parameters
        ),
        gains=Gains(k_d=gains.k_d, lam=gains.lam, k_pi=k_pi, k_h=gains.k_h),
    )


#: Convergence rate of law (8)'s excited directions in :func:`identification_first` [1/s]
#: (``K_π = M_w / rate``, ``M_w`` weighted by ``(K_D + F)⁻¹``): the large arms' value
#: (:data:`~.table_identification.TABLE_ADAPTATION_RATE`).
FIRST_ADAPTATION_RATE = 0.5
#: Height of the identification posture above the path's start, at most [m], and as a
#: fraction of the arm's reach (the large arms' 15 cm, less on a small arm).
FIRST_CLEARANCE = 0.15
FIRST_CLEARANCE_OF_REACH = 0.25
#: Window of the excitation monitor [s]: the registered scenarios' (``paper.EXCITATION_WINDOW``).
FIRST_EXCITATION_WINDOW = 10.0


def identification_first(
    task: Scenario,
    payload: float = 0.0,
    payload_center: ArrayLike = (0.0, 0.0, 0.0),
    duration: float = 15.0,
    seed: int = 0,
    motion: ExcitingTrajectory | None = None,
    limits: ExcitationLimits | None = None,
    cache: bool = True,
) -> Scenario:
    """``task`` with an identification phase first: ``paper-adaptive``'s method on any arm.

    The motion is designed for the arm now
    (:func:`~adaptive_interaction.reference.optimal_exciting_trajectory`: ``duration``
    seconds, 4 harmonics, the default :class:`~adaptive_interaction.reference.ExcitationLimits`,
    the tip at least 3 cm off the surface) about a pose above the path's start (at most
    :data:`FIRST_CLEARANCE`, or :data:`FIRST_CLEARANCE_OF_REACH` of the reach, halved until
    the arm reaches it, then nearer the base: :data:`POSTURE_PULLS`). The free phase runs
    the log-Cholesky law (8) with ``ĥ`` held
    (``Phase.IDENTIFY``), ``K_π`` at :data:`FIRST_ADAPTATION_RATE`, then ``π̂`` becomes the
    physical least-squares fit of the recorded motion; then the approach (3 s), a 1 s rest
    and ``task``. The simulated arm is integrated by RK4 where its friction allows it in
    a few substeps
    (:func:`~adaptive_interaction.simulation.friction_stiffness.accurate_integrator`).
    Designing the motion is the slow part (about 10 s on 3 joints, 35 s on 7: the
    optimiser's 20 starts and 60 SLSQP iterations); it is cached by the arm's model and the
    design's inputs (:mod:`.motion_cache`), so the next call on the same arm and task takes none
    of it. A body without a mass (a link with no ``<inertial>``) is held at zero.

    Args:
        task: A contact task on a :class:`~adaptive_interaction.simulation.ContactPlane`
            with an ``initial_guess`` (as :func:`~.any_arm.arm_task` builds).
        payload: A mass the controller is not told of, at the tool [kg], >= 0 (the plant's).
        payload_center: Its centre in the tool frame [m], shape (3,).
        duration: Length of the identification motion [s], > 0.
        seed: Seed of the optimiser's random starts.
        motion: An exciting motion to use instead of designing one (``duration``,
            ``seed``, ``limits`` and ``cache`` are then unused); see :func:`first_motion`.
        limits: The motion's bounds (default
            :class:`~adaptive_interaction.reference.ExcitationLimits`, each joint's in its
            unit: [rad] or [m]).
        cache: Keep the designed motion in :func:`.motion_cache.cache_folder` and read it
            back on the next call with the same inputs.

    Raises:
        InvalidArgument: Not a plane task, or no identification posture is reachable.
    """
    check_type("task", task, Scenario)
    check_type("task.contact", task.task.contact, ContactPlane)
    positive_scalar("payload", payload, allow_zero=True)
    duration = positive_scalar("duration", duration)
    if task.task.initial_guess is None:
        raise InvalidArgument("task", "a task with an initial_guess", "None")
    check_type("motion", motion, (ExcitingTrajectory, type(None)))
    if motion is None:
        motion, _ = first_motion(task, duration, seed=seed, limits=limits, cache=cache)
    free = motion
    plant = task.plant_model
    if payload > 0.0:
        plant = plant.with_payload(payload, center=vector("payload_center", payload_center, 3))
    base = task.replace(
        plant_robot=plant,
        approach_duration=3.0,
        settle_duration=1.0,
        free_phase=Phase.IDENTIFY,
        excitation_window=min(FIRST_EXCITATION_WINDOW, free.duration),
    )
    # The fit needs the simulated arm to follow the continuous dynamics: RK4 where the
    # friction allows it in a few substeps (semi-implicit Euler biases the fit).
    integration = accurate_integrator(plant, free.posture, task.dt)
    if integration is not None:
        base = base.replace(integrator=integration[0], physics_substeps=integration[1])
    return _identifying(base, free, FIRST_ADAPTATION_RATE, weighted=True).replace(
        # An unknown payload may make a body many times heavier (finger_edu: 8 times): the
        # law keeps its designed rate as the masses move.
        log_cholesky_relinearization=LOG_CHOLESKY_RELINEARIZATION,
        name=f"{task.name}-identified",
        description=f"{task.description}; identified first ({free.duration:g} s of motion)",
    )


def first_motion(
    task: Scenario,
    duration: float = 15.0,
    *,
    seed: int = 0,
    limits: ExcitationLimits | None = None,
    cache: bool = True,
    progress: Callable[[int, int], None] | None = None,
) -> tuple[ExcitingTrajectory, bool]:
    """The identification motion :func:`identification_first` runs before ``task``, and
    whether it came from the cache: the optimal exciting motion about a pose above the
    path's start (:func:`~.motion_cache.designed_motion`; ``progress(done, total)`` while
    it is designed)."""
    check_type("task", task, Scenario)
    check_type("task.contact", task.task.contact, ContactPlane)
    check_type("limits", limits, (ExcitationLimits, type(None)))
    duration = positive_scalar("duration", duration)
    if task.task.initial_guess is None:
        raise InvalidArgument("task", "a task with an initial_guess", "None")
    robot = task.robot
    reach = arm_reach(robot)
    height = min(FIRST_CLEARANCE, FIRST_CLEARANCE_OF_REACH * reach.reach)
    normal = np.asarray(task.task.contact.normal, dtype=float)
    return designed_motion(
        robot,
        _posture_above(task, reach.base, height, limits or ExcitationLimits()),
        duration,
        harmonics=OPTIMAL_HARMONICS,
        base_frequency=4.0 * np.pi / duration,  # two periods in the window, as the cache
        limits=limits,
        surface=(np.asarray(task.task.contact.point, dtype=float), normal),
        seed=seed,
        cache=cache,
        progress=progress,
    )


#: Tries of the identification posture's height: halved each time.
POSTURE_TRIES = 4
#: Fractions of the way from the path's start toward the base (across the surface's
#: normal) tried for the identification posture, after the start itself: an arm stretched
#: out to the start (PR2's elbow 0.06 rad from straight) or barely holding itself there
#: bends and holds more easily nearer its base.
POSTURE_PULLS = (0.0, 0.25, 0.5)


def _posture_above(
    task: Scenario, base: np.ndarray, height: float, limits: ExcitationLimits
) -> np.ndarray:
    """A configuration with the tip above the path's start, ``height`` off the surface,
    halved (down to an eighth), then the same nearer the arm's ``base`` [m], shape (3,)
    (:data:`POSTURE_PULLS`), until the task's own IK reaches it from the task's initial
    guess with every joint inside its limits less the motion's margin (a slide near its
    end has no room to move) and every drive holding the arm there with its share of the
    effort."""
    tracker = build_tracker(task)
    assert task.task.initial_guess is not None
    normal = np.asarray(task.task.contact.normal, dtype=float)
    toward_base = base - task.task.path.start
    toward_base -= (toward_base @ normal) * normal  # along the surface
    reasons = []  # the last try's reason at each pull
    for pull in POSTURE_PULLS:
        start = task.task.path.start + pull * toward_base
        for k in range(POSTURE_TRIES):
            target = start - height * 0.5**k * normal
            try:
                q = tracker.solve(task.task.initial_guess, target)
            except UnreachableTarget as unreachable:
                reason = str(unreachable)
                continue
            reason = _no_room_or_weak(task.robot, q, limits)
            if not reason:
                return q
        reasons.append(reason)
    nearer = ", ".join(f"{pull:.0%}" for pull in POSTURE_PULLS[1:])
    raise InvalidArgument(
        "task",
        "a pose above the path's start for the identification motion",
        f"{reasons[0]}; and {nearer} of the way to the base: {reasons[-1]}",
    )


def _no_room_or_weak(robot: Robot, q: np.ndarray, limits: ExcitationLimits) -> str:
    """Why the identification motion cannot start at ``q`` (a joint within the motion's
    margin of a limit, or one that needs over its share of effort to hold the arm), or
    ``""``."""
    model = robot.model
    margin = limits.per_joint(robot)[0]
    tight = _joint_without_room(robot, q, margin)
    if tight is not None:
        j, i = tight
        return (
            f"joint {robot.joint_names[j]!r} at {q[i]:.4g}, within {margin[j]:.3g} of "
            f"its limits [{model.lowerPositionLimit[i]:.4g}, "
            f"{model.upperPositionLimit[i]:.4g}] {'m' if robot.prismatic[j] else 'rad'}"
        )
    weak = _joint_too_weak(robot, q, limits.torque_fraction)
    if weak is not None:
        j, holding = weak
        return (
            f"joint {robot.joint_names[j]!r} needs {holding:.3g} of its URDF effort "
            f"limit {model.effortLimit[j]:.3g} to hold the arm there, over the "
            f"{limits.torque_fraction:.0%} the motion may use (a real arm may have a "
            "gravity spring its URDF lacks)"
        )
    return ""


def _joint_too_weak(robot: Robot, q: np.ndarray, fraction: float) -> tuple[int, float] | None:
    """``(velocity index, holding torque)`` of the first joint whose holding torque at
    ``q`` exceeds ``fraction`` of its URDF effort limit (no motion would fit), or ``None``."""
    model = robot.model
    holding = np.abs(pin.computeGeneralizedGravity(model, model.createData(), q))
    effort = np.asarray(model.effortLimit, dtype=float)
    over = np.flatnonzero((effort > 0) & (holding > fraction * effort))
    return (int(over[0]), float(holding[over[0]])) if over.size else None


def _joint_without_room(robot: Robot, q: np.ndarray, margin: np.ndarray) -> tuple[int, int] | None:
    """``(velocity index, position index)`` of the first joint of ``q`` within ``margin``
    (nv,) of a position limit, or ``None``."""
    model = robot.model
    limited = limited_coordinates(model)  # (a URDF's empty 0..0 range is no limit)
    for joint in model.joints[1:]:
        i, j = joint.idx_q, joint.idx_v
        lower, upper = model.lowerPositionLimit[i], model.upperPositionLimit[i]
        if joint.nq == 1 and limited[i] and not lower + margin[j] < q[i] < upper - margin[j]:
            return j, i
    return None
