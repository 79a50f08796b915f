"""Optimal exciting trajectories: Fourier coefficients that minimise ``cond(M_b)`` (eq. 12).

The motion is the windowed finite Fourier series of :class:`~.exciting.ExcitingTrajectory`
at harmonic frequencies ``ω_k = k ω_f`` (``k = 1 … K``)::

    q_j(t) = q0_j + w(t) Σ_k (a_jk sin(ω_k t) + b_jk cos(ω_k t)),   w(t) = sin⁴(π t / T),

so it starts and ends at rest at ``q0``. The coefficients ``(a, b)`` minimise the condition
number of the diagonally normalised information matrix of the *base* regressor along the
motion (Swevers, Ganseman, Tükel, De Schutter & Van Brussel, "Optimal robot excitation and
identification", IEEE T-RA 13(5), 1997; Gautier & Khalil, "Exciting trajectories for the
identification of base inertial parameters of robots", IJRR 11(4), 1992)::

    M_b = mean_k Y_b(q_k, q̇_k, q̈_k)ᵀ Y_b(q_k, q̇_k, q̈_k),   M̄ = D^{-1/2} M_b D^{-1/2},
    D = diag(M_b),   minimise log(λ_max(M̄) / λ_min(M̄)),

subject, at every sample, to the joint position limits (less a margin), velocity,
acceleration and torque bounds (:class:`ExcitationLimits`) and a clearance of the tip from a
surface; scipy's SLSQP with finite-difference gradients. The normalisation makes the
criterion independent of the parameters' units; ``λ_min(M̄)`` is the *smallest normalised
eigenvalue* (1 would be ideal; law (8) converges along the weakest direction at a rate
proportional to it).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike
from scipy.optimize import minimize

from .._validation import FloatArray, positive_scalar, vector
from ..dynamics.regressor import Regressor
from ..errors import InvalidArgument
from ..robot import Robot
from ..robot.model import limited_coordinates
from .exciting import ExcitingTrajectory

#: One sample ``(q, q̇, q̈)`` of a motion.
State = tuple[FloatArray, FloatArray, FloatArray]

__all__ = [
    "CHECK_SAMPLES",
    "ExcitationLimits",
    "ExcitationQuality",
    "excitation_quality",
    "fourier_trajectory",
    "limit_margins",
    "optimal_exciting_trajectory",
]


#: Samples on which :func:`optimal_exciting_trajectory` checks its result's bounds.
CHECK_SAMPLES = 3000
#: The largest position margin, as a fraction of the joint's range.
MARGIN_OF_RANGE = 0.2


@dataclass(frozen=True)
class ExcitationLimits:
    """Bounds an exciting motion must respect at every instant.

    Each bound is in the joint's own unit: a revolute joint's in [rad], a prismatic
    joint's in [m] (the ``prismatic_*`` fields: 0.1 rad of margin is 57 mm at half a metre,
    so a slide gets 1 cm; its speed and acceleration caps are a light linear axis's).
    A margin larger than a fifth of the joint's range is cut to that, so that a short
    joint keeps room to move.

    Attributes:
        position_margin: Clearance from each revolute joint's position limits [rad].
        velocity_fraction: ``|q̇_j| <= fraction · velocityLimit_j`` (the URDF's; a limit of
            0, a URDF without one, leaves the cap alone).
        velocity_cap: ... and ``<= velocity_cap`` [rad/s] (URDFs list motor maxima).
        acceleration: ``|q̈_j| <= acceleration`` [rad/s²].
        torque_fraction: ``|τ_j| <= fraction · effortLimit_j`` (inverse dynamics).
        clearance: Smallest distance of the tip from the surface [m] (when one is given).
        prismatic_margin: Clearance from a prismatic joint's limits [m].
        prismatic_velocity_cap: A prismatic joint's speed cap [m/s].
        prismatic_acceleration: A prismatic joint's acceleration bound [m/s²].
    """

    position_margin: float = 0.1
    velocity_fraction: float = 0.9
    velocity_cap: float = 2.0
    acceleration: float = 8.0
    torque_fraction: float = 0.8
    clearance: float = 0.03
    prismatic_margin: float = 0.01
    prismatic_velocity_cap: float = 0.5
    prismatic_acceleration: float = 2.0

    def __post_init__(self) -> None:
        for name, value in dataclasses.asdict(self).items():
            if name == "torque_fraction" or name == "velocity_fraction":
                if not (isinstance(value, (int, float)) and 0.0 < value <= 1.0):
                    raise InvalidArgument(name, "a fraction in (0, 1]", value)
            else:
                positive_scalar(name, value)

    def per_joint(self, robot: Robot) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(margin, velocity cap, acceleration)`` of each velocity coordinate, shapes
        (nv,) each, in its unit ([rad], [rad/s], [rad/s²] or [m], [m/s], [m/s²])."""
        linear = robot.prismatic
        margin = np.where(linear, self.prismatic_margin, self.position_margin)
        model = robot.model
        for i, v in _limited_coordinates(model):
            span = model.upperPositionLimit[i] - model.lowerPositionLimit[i]
            margin[v] = min(margin[v], MARGIN_OF_RANGE * span)
        velocity = np.where(linear, self.prismatic_velocity_cap, self.velocity_cap)
        acceleration = np.where(linear, self.prismatic_acceleration, self.acceleration)
        return margin, velocity, acceleration


@dataclass(frozen=True)
class ExcitationQuality:
    """How well a motion excites the base parameters.

    Attributes:
        condition: ``λ_max / λ_min`` of the normalised base information matrix ``M̄``.
        smallest_eigenvalue: ``λ_min(M̄)`` (``M̄`` has unit diagonal).
        n_base: Number of base parameters.
    """

    condition: float
    smallest_eigenvalue: float
    n_base: int


def fourier_trajectory(
    posture: ArrayLike,
    sine: ArrayLike,
    cosine: ArrayLike,
    base_frequency: float,
    duration: float,
    model: pin.Model | None = None,
) -> ExcitingTrajectory:
    """The windowed Fourier series with coefficients ``a = sine``, ``b = cosine`` (nv, K).

    ``a sin(ω t) + b cos(ω t) = A sin(ω t + φ)`` with ``A = √(a² + b²)``,
    ``φ = atan2(b, a)``; frequencies ``ω_k = k · base_frequency`` [rad/s].
    """
    a, b = np.atleast_2d(np.asarray(sine, dtype=float)), np.atleast_2d(np.asarray(cosine, float))
    if a.shape != b.shape:
        raise InvalidArgument("cosine", f"the shape of sine {a.shape}", b.shape)
    positive_scalar("base_frequency", base_frequency)
    k = np.arange(1, a.shape[1] + 1, dtype=float)
    frequencies = np.broadcast_to(base_frequency * k, a.shape).copy()
    q0 = np.asarray(posture, dtype=float)
    return ExcitingTrajectory(
        q0, np.hypot(a, b), frequencies, np.arctan2(b, a), float(duration), model
    )


def _samples(trajectory: ExcitingTrajectory, count: int) -> list[State]:
    """``(q, q̇, q̈)`` at ``count`` interior instants, evenly spaced."""
    times = np.linspace(0.0, trajectory.duration, count + 2)[1:-1]
    return list(zip(*trajectory.samples(times), strict=True))


def _normalised_spectrum(regressor: Regressor, samples: list[State]) -> FloatArray:
    """Eigenvalues of ``M̄`` along ``samples`` (ascending): the information matrix (12)
    normalised to a unit diagonal."""
    M = regressor.information_matrix(samples)
    d = np.sqrt(np.maximum(np.diag(M), 1e-300))
    return np.asarray(np.linalg.eigvalsh(M / np.outer(d, d)))


def excitation_quality(
    regressor: Regressor, trajectory: ExcitingTrajectory, samples: int = 400
) -> ExcitationQuality:
    """Condition number and smallest eigenvalue of ``M̄`` (module docstring) along a motion.

    Args:
        regressor: A regressor in base coordinates (``Regressor(robot, base=True)``).
        trajectory: The motion, sampled at ``samples`` interior instants (perfect tracking).
        samples: Number of samples, >= 1.
    """
    if not isinstance(regressor, Regressor) or regressor.base is None:
        raise InvalidArgument("regressor", "a Regressor with base=True", regressor)
    eigenvalues = _normalised_spectrum(regressor, _samples(trajectory, samples))
    smallest = float(max(eigenvalues[0], 1e-300))
    return ExcitationQuality(float(eigenvalues[-1] / smallest), smallest, regressor.n_params)


def _limited_coordinates(model: pin.Model) -> list[tuple[int, int]]:
    """``(idx_q, idx_v)`` of each one-coordinate joint with a position limit (a finite,
    non-empty range: a URDF's 0..0 is none, :func:`~adaptive_interaction.robot.model.
    limited_coordinates`)."""
    limited = limited_coordinates(model)
    return [
        (joint.idx_q, joint.idx_v)
        for joint in model.joints[1:]
        if joint.nq == 1 and limited[joint.idx_q]
    ]


def limit_margins(
    robot: Robot,
    trajectory: ExcitingTrajectory,
    limits: ExcitationLimits,
    surface: tuple[ArrayLike, ArrayLike] | None = None,
    samples: int = 400,
) -> dict[str, FloatArray]:
    """Normalised margins of a motion to each bound (>= 0: inside), worst over samples.

    Keys: ``"position"``, ``"velocity"``, ``"acceleration"``, ``"torque"`` (per DOF,
    shape (nv,), e.g. ``1 − max|q̇_j| / bound_j``; position: distance to the nearer limit
    less the margin, over the margin) and ``"clearance"`` (shape (1,): tip distance from
    ``surface = (point, normal)`` (normal into the surface) less the clearance, over it).
    """
    return _margins(robot, _samples(trajectory, samples), limits, surface)


def _margins(
    robot: Robot,
    states: list[State],
    limits: ExcitationLimits,
    surface: tuple[ArrayLike, ArrayLike] | None,
) -> dict[str, FloatArray]:
    """:func:`limit_margins` at the sampled ``states``."""
    model, data = robot.model, robot.model.createData()
    q = np.array([s[0] for s in states])
    dq = np.abs(np.array([s[1] for s in states]))
    ddq_all = np.array([s[2] for s in states])
    margin, velocity_cap, acceleration = limits.per_joint(robot)
    urdf_speed = np.asarray(model.velocityLimit, dtype=float)  # (0: a URDF without one)
    speed = np.where(urdf_speed > 0, limits.velocity_fraction * urdf_speed, np.inf)
    velocity = np.minimum(speed, velocity_cap)
    effort = limits.torque_fraction * np.asarray(model.effortLimit)
    torque = np.abs(
        np.array([pin.rnea(model, data, s[0], s[1], s[2]) for s in states])
        + model.armature * ddq_all
        + model.damping * np.array([s[1] for s in states])
    )
    position = np.ones(model.nv)
    for i, v in _limited_coordinates(model):
        gap = np.minimum(
            q[:, i] - model.lowerPositionLimit[i], model.upperPositionLimit[i] - q[:, i]
        )
        position[v] = (gap.min() - margin[v]) / margin[v]
    out = {
        "position": position,
        "velocity": 1.0 - dq.max(axis=0) / velocity,
        "acceleration": 1.0 - np.abs(ddq_all).max(axis=0) / acceleration,
        "torque": 1.0 - torque.max(axis=0) / np.where(effort > 0, effort, np.inf),
        "clearance": np.ones(1),
    }
    if surface is not None:
        point, normal = vector("point", surface[0], 3), vector("normal", surface[1], 3)
        heights = []
        for state in states:
            pin.forwardKinematics(model, data, state[0])
            pin.updateFramePlacement(model, data, robot.tip_frame_id)
            heights.append(-float(normal @ (data.oMf[robot.tip_frame_id].translation - point)))
        out["clearance"] = np.array([(min(heights) - limits.clearance) / limits.clearance])
    return out


def optimal_exciting_trajectory(
    robot: Robot,
    posture: ArrayLike,
    duration: float,
    *,
    harmonics: int = 5,
    base_frequency: float | None = None,
    limits: ExcitationLimits | None = None,
    surface: tuple[ArrayLike, ArrayLike] | None = None,
    samples: int = 120,
    seed: int = 0,
    starts: int = 20,
    max_iterations: int = 60,
    progress: Callable[[int, int], None] | None = None,
) -> tuple[ExcitingTrajectory, ExcitationQuality]:
    """The windowed Fourier motion about ``posture`` that minimises ``cond(M̄)``.

    Args:
        robot: The robot (the base regressor of ``Regressor(robot, base=True)``).
        posture: ``q0``, shape (nq,).
        duration: ``T`` [s], > 0.
        harmonics: ``K``, number of harmonics per joint, >= 1.
        base_frequency: ``ω_f`` [rad/s]; default ``6π / T`` (three periods in the window).
        limits: The bounds (default :class:`ExcitationLimits`()).
        surface: ``(point, normal)`` of a plane the tip keeps ``limits.clearance`` from.
        samples: Constraint and criterion samples along the motion.
        seed: Seed of the random starting coefficients.
        starts: Number of random coefficient sets scaled to the bounds; SLSQP starts from
            the best of them.
        max_iterations: SLSQP iterations (one run, from the best start).
        progress: Called as ``progress(done, total)`` after each start and each SLSQP
            iteration (``total = starts + max_iterations``; SLSQP may stop earlier).

    Returns:
        The motion and its :class:`ExcitationQuality` (on 400 samples). The SLSQP result
        is shrunk (by 2 % steps) until the bounds also hold on :data:`CHECK_SAMPLES`
        samples, not only on the ``samples`` it was optimised on.

    Raises:
        InvalidArgument: Bad arguments, or no start satisfies the limits.
    """
    if not isinstance(robot, Robot):
        raise InvalidArgument("robot", "an adaptive_interaction.Robot", type(robot).__name__)
    limits = ExcitationLimits() if limits is None else limits
    q0 = vector("posture", posture, robot.nq)
    duration = positive_scalar("duration", duration)
    if not isinstance(harmonics, int) or harmonics < 1:
        raise InvalidArgument("harmonics", "an integer >= 1", repr(harmonics))
    omega = 6.0 * math.pi / duration if base_frequency is None else base_frequency
    model = None if robot.nq == robot.nv else robot.model
    base = Regressor(robot, base=True)
    shape = (robot.nv, harmonics)

    def build(x: FloatArray) -> ExcitingTrajectory:
        a, b = x.reshape(2, *shape)
        return fourier_trajectory(q0, a, b, omega, duration, model)

    cache: dict[bytes, tuple[float, FloatArray]] = {}

    def evaluate(x: FloatArray) -> tuple[float, FloatArray]:
        key = x.tobytes()
        if key not in cache:
            states = _samples(build(x), samples)
            margins = _margins(robot, states, limits, surface)
            eigenvalues = _normalised_spectrum(base, states)
            cost = math.log(eigenvalues[-1] / max(eigenvalues[0], 1e-300))
            if len(cache) > 256:
                cache.clear()
            cache[key] = (cost, np.concatenate(list(margins.values())))
        return cache[key]

    total = starts + max_iterations
    report = progress if progress is not None else (lambda done, total: None)
    try:
        x0 = _best_start(np.random.default_rng(seed), shape, evaluate, starts, total, report)
    except _NoRoom:
        at_rest = limit_margins(robot, build(np.zeros(2 * robot.nv * harmonics)), limits, surface)
        raise InvalidArgument("limits", *_tightest(robot, q0, at_rest, limits)) from None
    iterations = [starts]

    def iterated(_: FloatArray) -> None:
        iterations[0] += 1
        report(iterations[0], total)

    result = minimize(
        lambda x: evaluate(x)[0],
        x0,
        method="SLSQP",
        constraints=[{"type": "ineq", "fun": lambda x: evaluate(x)[1]}],
        options={"maxiter": max_iterations, "eps": 1e-5},
        callback=iterated,
    )
    report(total, total)
    best = result.x if np.all(evaluate(result.x)[1] >= 0.0) else x0
    trajectory = _within_limits(build, best, robot, limits, surface)
    return trajectory, excitation_quality(base, trajectory)


def _within_limits(
    build: Callable[[FloatArray], ExcitingTrajectory],
    x: FloatArray,
    robot: Robot,
    limits: ExcitationLimits,
    surface: tuple[ArrayLike, ArrayLike] | None,
) -> ExcitingTrajectory:
    """The motion of coefficients ``x``, which meets the bounds at the optimisation's
    samples, shrunk by 2 % steps until it meets them on :data:`CHECK_SAMPLES` samples."""
    for _ in range(50):
        trajectory = build(x)
        margins = limit_margins(robot, trajectory, limits, surface, CHECK_SAMPLES)
        if all(np.all(m >= 0.0) for m in margins.values()):
            break
        x = 0.98 * x
    return trajectory


def _best_start(
    rng: np.random.Generator,
    shape: tuple[int, int],
    evaluate: Callable[[FloatArray], tuple[float, FloatArray]],
    starts: int,
    total: int,
    report: Callable[[int, int], None],
) -> FloatArray:
    """The best of ``starts`` random starts (:func:`_scaled_start`), each reported."""
    candidates = []
    for start in range(starts):
        candidates.append(_scaled_start(rng, shape, evaluate))
        report(start + 1, total)
    return min(candidates, key=lambda x: evaluate(x)[0])


def _scaled_start(
    rng: np.random.Generator,
    shape: tuple[int, int],
    evaluate: Callable[[FloatArray], tuple[float, FloatArray]],
) -> FloatArray:
    """Random coefficients ``∝ 1 / k``, scaled (bisection) to the largest motion inside
    every bound."""
    k = np.arange(1, shape[1] + 1, dtype=float)
    direction = np.concatenate([(rng.normal(size=shape) / k).ravel() for _ in range(2)])

    def feasible(scale: float) -> bool:
        return bool(np.all(evaluate(scale * direction)[1] >= 0.0))

    low, high = 0.0, 0.25
    while feasible(high) and high < 16.0:
        low, high = high, 2.0 * high
    for _ in range(8):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if feasible(middle) else (low, middle)
    if low == 0.0:
        raise _NoRoom
    return low * direction


class _NoRoom(Exception):
    """No motion about the posture, however small, meets every bound."""


def _tightest(
    robot: Robot, q0: FloatArray, at_rest: dict[str, FloatArray], limits: ExcitationLimits
) -> tuple[str, str]:
    """``(expected, got)`` of the refusal: the bound the posture itself breaks, by name."""
    key = min(at_rest, key=lambda k: float(np.min(at_rest[k])))
    v = int(np.argmin(at_rest[key]))
    name = robot.joint_names[v] if key != "clearance" else ""
    unit = "m" if key != "clearance" and robot.prismatic[v] else "rad"
    expected = "bounds some small motion about the posture meets"
    limited = {w: i for i, w in _limited_coordinates(robot.model)}
    if key == "position" and v in limited:
        margin = limits.per_joint(robot)[0][v]
        model = robot.model
        i = limited[v]
        return expected, (
            f"joint {name!r} at {q0[i]:.4g} {unit}, within its margin {margin:.3g} {unit} of "
            f"its limits [{model.lowerPositionLimit[i]:.4g}, {model.upperPositionLimit[i]:.4g}]"
            f" {unit}: move the posture, or lower the margin"
        )
    if key == "torque":
        effort = robot.model.effortLimit[v]
        force = "N" if unit == "m" else "N m"
        return expected, (
            f"joint {name!r} needs over {limits.torque_fraction:.0%} of its effort limit "
            f"{effort:.4g} {force} to hold the posture"
        )
    if key == "clearance":
        return expected, f"the tip within {limits.clearance:g} m of the surface at the posture"
    return expected, f"joint {name!r}'s {key} bound is broken at rest ({at_rest[key][v]:.3g})"
