"""Exciting joint trajectories for identification (eq. 12: persistent excitation)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import FloatArray, positive_scalar, vector
from ..errors import InvalidArgument
from ..robot import Robot


@dataclass(frozen=True)
class ExcitingTrajectory:
    """Joint trajectory for parameter identification: a windowed sum of sines about a posture.

    ``q(t) = q0 + w(t) Σ_k a_k sin(ω_k t + φ_k)`` with the window
    ``w(t) = sin⁴(π t / T)``, so the trajectory starts and ends at ``q0`` at rest with zero
    acceleration (it joins the contact task smoothly). Several incommensurate frequencies
    per joint make ``∫ Yᵀ Y dt`` well conditioned (persistent excitation, eq. 12).

    Attributes:
        posture: ``q0``, shape (nq,) [rad].
        amplitudes: ``a``, shape (nv, K) [rad].
        frequencies: ``ω``, shape (nv, K) [rad/s].
        phases: ``φ``, shape (nv, K) [rad].
        duration: ``T`` [s].
        model: Set when ``nq != nv``: ``q = q0 ⊕ w(t) Σ …`` (Pinocchio's integrate).
    """

    posture: FloatArray
    amplitudes: FloatArray
    frequencies: FloatArray
    phases: FloatArray
    duration: float
    model: pin.Model | None = None

    @property
    def final_posture(self) -> FloatArray:
        """Where the trajectory ends (``q0``: the window closes)."""
        return self.posture

    def sample(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(q, q̇, q̈)`` at time ``t`` [s], each (nv,)."""
        T = self.duration
        tc = min(max(t, 0.0), T)
        c = math.pi / T
        s_, c_ = math.sin(c * tc), math.cos(c * tc)
        w = s_**4
        dw = 4.0 * s_**3 * c_ * c
        ddw = (12.0 * s_**2 * c_**2 - 4.0 * s_**4) * c * c
        arg = self.frequencies * tc + self.phases
        sin_, cos_ = np.sin(arg), np.cos(arg)
        f = np.sum(self.amplitudes * sin_, axis=1)
        df = np.sum(self.amplitudes * self.frequencies * cos_, axis=1)
        ddf = -np.sum(self.amplitudes * self.frequencies**2 * sin_, axis=1)
        offset = w * f
        q = (
            self.posture + offset
            if self.model is None
            else pin.integrate(self.model, self.posture, offset)
        )
        return q, dw * f + w * df, ddw * f + 2.0 * dw * df + w * ddf

    def samples(self, times: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(q, q̇, q̈)`` at each of ``times`` [s] (shape (n,)), shapes (n, nq), (n, nv),
        (n, nv): :meth:`sample` in one pass (to rounding: NumPy's vector ``sin`` may differ
        from ``math.sin`` in the last bit)."""
        T = self.duration
        tc = np.clip(np.asarray(times, dtype=float), 0.0, T)
        c = math.pi / T
        s_, c_ = np.sin(c * tc), np.cos(c * tc)
        w = s_**4
        dw = 4.0 * s_**3 * c_ * c
        ddw = (12.0 * s_**2 * c_**2 - 4.0 * s_**4) * c * c
        arg = self.frequencies * tc[:, None, None] + self.phases  # (n, nv, K)
        sin_, cos_ = np.sin(arg), np.cos(arg)
        f = np.sum(self.amplitudes * sin_, axis=2)
        df = np.sum(self.amplitudes * self.frequencies * cos_, axis=2)
        ddf = -np.sum(self.amplitudes * self.frequencies**2 * sin_, axis=2)
        offset = w[:, None] * f
        if self.model is None:
            q = self.posture + offset
        else:
            q = np.array([pin.integrate(self.model, self.posture, o) for o in offset])
        dq = dw[:, None] * f + w[:, None] * df
        ddq = ddw[:, None] * f + 2.0 * dw[:, None] * df + w[:, None] * ddf
        return q, dq, ddq

    @classmethod
    def random(
        cls,
        posture: ArrayLike,
        duration: float,
        amplitude: float = 0.5,
        base_frequency: float = 1.0,
        harmonics: int = 3,
        seed: int = 0,
        model: pin.Model | None = None,
    ) -> ExcitingTrajectory:
        """A reproducible exciting trajectory about ``posture``.

        Args:
            posture: ``q0``, shape (nv,) [rad].
            duration: ``T`` [s], > 0.
            amplitude: Bound on the sum of amplitudes per joint [rad], > 0.
            base_frequency: Lowest frequency [rad/s]; others are scaled by ``√2, √3, …``.
            harmonics: Number of sines per joint, >= 1.
            seed: Seed of the phases.
            model: Needed when ``nq != nv`` (continuous joints): the posture is then a
                configuration and the sines act in the tangent space.
        """
        q0 = vector("posture", posture, model.nq if model is not None else np.size(posture))
        if q0.ndim != 1 or q0.size == 0:
            raise InvalidArgument("posture", "a non-empty configuration vector", q0)
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise InvalidArgument("seed", "an integer >= 0", repr(seed))
        positive_scalar("duration", duration)
        positive_scalar("amplitude", amplitude)
        positive_scalar("base_frequency", base_frequency)
        if not isinstance(harmonics, int) or harmonics < 1:
            raise InvalidArgument("harmonics", "an integer >= 1", repr(harmonics))
        nv = q0.shape[0] if model is None else model.nv
        rng = np.random.default_rng(seed)
        ratios = np.sqrt(np.arange(1, harmonics * nv + 1, dtype=float)).reshape(nv, harmonics)
        frequencies = base_frequency * ratios
        amplitudes = np.full((nv, harmonics), amplitude / harmonics)
        phases = rng.uniform(0.0, 2.0 * math.pi, size=(nv, harmonics))
        return cls(q0, amplitudes, frequencies, phases, float(duration), model)


def exciting_trajectory(
    robot: Robot,
    duration: float,
    posture: ArrayLike | None = None,
    margin: float = 0.1,
    max_amplitude: float = 0.8,
    base_frequency: float = 1.0,
    harmonics: int = 3,
    seed: int = 0,
) -> ExcitingTrajectory:
    """An exciting finite Fourier series for any robot, inside its joint limits.

    Each joint gets ``harmonics`` sines whose amplitudes sum to
    ``a_j = min(max_amplitude, d_j − margin)``, with ``d_j`` the distance from the posture
    to the nearer limit of joint ``j`` (unlimited joints: ``max_amplitude``). Since
    ``|w(t) Σ_k a_jk sin(…)| ≤ a_j``, the trajectory stays ``margin`` inside every limit
    at all times (not only at samples).

    Args:
        robot: The robot (its model's position limits are used).
        duration: ``T`` [s], > 0.
        posture: ``q0`` (nq,); default the middle of the limits (the robot's reference
            posture on unlimited joints).
        margin: Clearance from the limits [rad or m], >= 0.
        max_amplitude: Cap on the per-joint amplitude [rad or m], > 0.
        base_frequency, harmonics, seed: As in :meth:`ExcitingTrajectory.random`.

    Raises:
        InvalidArgument: The posture is closer than ``margin`` to a limit.
    """
    if not isinstance(robot, Robot):
        raise InvalidArgument("robot", "an adaptive_interaction.Robot", type(robot).__name__)
    model = robot.model
    margin = positive_scalar("margin", margin, allow_zero=True)
    max_amplitude = positive_scalar("max_amplitude", max_amplitude)
    lower = np.asarray(model.lowerPositionLimit, dtype=float)
    upper = np.asarray(model.upperPositionLimit, dtype=float)
    vector_q = model.nq == model.nv
    limited = np.isfinite(lower) & np.isfinite(upper) & (upper - lower < 1e3)
    if posture is None:
        q0 = np.array(robot.reference_posture, dtype=float)
        single = np.zeros(model.nq, dtype=bool)  # coordinates of one-coordinate joints
        for j in range(1, model.njoints):
            if model.joints[j].nq == 1:
                single[model.joints[j].idx_q] = True
        q0 = np.where(limited & single, 0.5 * (lower + upper), q0)
    else:
        q0 = vector("posture", posture, model.nq)
    amplitudes = np.full(model.nv, max_amplitude)
    if vector_q:
        distance = np.where(limited, np.minimum(q0 - lower, upper - q0), np.inf)
        if np.any(distance <= margin):
            joint = int(np.argmin(distance))
            raise InvalidArgument(
                "posture",
                f"a posture more than margin = {margin} inside the limits",
                f"joint {joint} at {q0[joint]:.4g} in [{lower[joint]:.4g}, {upper[joint]:.4g}]",
            )
        amplitudes = np.minimum(amplitudes, distance - margin)
    else:
        # Continuous joints (nq != nv): limit the revolute ones that have finite limits.
        for j in range(1, model.njoints):
            joint = model.joints[j]
            if joint.nq == joint.nv == 1:
                i, v = joint.idx_q, joint.idx_v
                if limited[i]:
                    d = min(q0[i] - lower[i], upper[i] - q0[i])
                    if d <= margin:
                        raise InvalidArgument(
                            "posture", f"joint {j} more than {margin} inside its limits", q0[i]
                        )
                    amplitudes[v] = min(amplitudes[v], d - margin)
    trajectory = ExcitingTrajectory.random(
        q0,
        duration,
        amplitude=1.0,
        base_frequency=base_frequency,
        harmonics=harmonics,
        seed=seed,
        model=None if vector_q else model,
    )
    return dataclasses.replace(trajectory, amplitudes=trajectory.amplitudes * amplitudes[:, None])
