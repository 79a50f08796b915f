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

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike
from scipy.optimize import minimize

from .._validation import FloatArray, positive_scalar, vector
from ..dynamics.information import information_matrix
from ..dynamics.regressor import Regressor
from ..errors import InvalidArgument
from ..robot import Robot
from .excitation_limits import (
    ExcitationLimits,
    State,
    limit_margins,
    margins_at,
    sampled_states,
    tightest_bound,
)
from .exciting import ExcitingTrajectory

__all__ = [
    "CHECK_SAMPLES",
    "ExcitationQuality",
    "excitation_quality",
    "fourier_trajectory",
    "optimal_exciting_trajectory",
]


#: Samples on which :func:`optimal_exciting_trajectory` checks its result's bounds.
CHECK_SAMPLES = 3000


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


def _normalised_spectrum(regressor: Regressor, samples: list[State]) -> FloatArray:
    """Eigenvalues of ``M̄`` along ``samples`` (ascending): the information matrix (12)
    normalised to a unit diagonal."""
    M = information_matrix(regressor, samples)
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
    eigenvalues = _normalised_spectrum(regressor, sampled_states(trajectory, samples))
    smallest = float(max(eigenvalues[0], 1e-300))
    return ExcitationQuality(float(eigenvalues[-1] / smallest), smallest, regressor.n_params)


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
        limits: The bounds (default ``ExcitationLimits()``).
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
            states = sampled_states(build(x), samples)
            margins = margins_at(robot, states, limits, surface)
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
        raise InvalidArgument("limits", *tightest_bound(robot, q0, at_rest, limits)) from None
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
