"""The gains a controller runs with as they change: a blend between two gains, and the
schedule that checks each control period against them (``Λ dt`` and the damping's rate)."""

from __future__ import annotations

import warnings

import numpy as np

from .._validation import FloatArray, positive_diagonal, positive_scalar
from ..errors import DivergingDamping, ModelError
from ..robot import Robot
from .gains import (
    DIVERGING_DAMPING_STEP,
    Gains,
    checked_period,
    damping_rate,
    valid_configuration,
)


class GainBlend:
    """``K_D`` and ``Λ`` moving linearly from old to new values over ``duration`` [s].

    ``K_D`` and ``Λ`` enter the torque (7) directly, so a sudden change is a torque step; a
    blend is the bumpless transfer. Shapes (nv,).
    """

    def __init__(
        self,
        start: tuple[FloatArray, FloatArray],
        end: tuple[FloatArray, FloatArray],
        duration: float,
    ) -> None:
        self.start, self.end, self.duration = start, end, duration
        self.elapsed = 0.0

    def advance(self, dt: float) -> tuple[FloatArray, FloatArray, bool]:
        """Advance by ``dt`` [s]; return ``(K_D, Λ, finished)`` at the new time."""
        self.elapsed += dt
        return self.at(self.elapsed)

    def at(self, elapsed: float) -> tuple[FloatArray, FloatArray, bool]:
        """``(K_D, Λ, finished)`` at ``elapsed`` [s] into the blend."""
        alpha = min(1.0, elapsed / self.duration)
        (k_d0, lam0), (k_d1, lam1) = self.start, self.end
        k_d = (1.0 - alpha) * k_d0 + alpha * k_d1
        lam = (1.0 - alpha) * lam0 + alpha * lam1
        return k_d, lam, alpha >= 1.0


class GainSchedule:
    """The gains in force: the :class:`Gains` and the ``K_D``, ``Λ`` diagonals (nv,) that
    the torque uses, which a change can blend over time (:class:`GainBlend`).

    Args:
        gains: The initial gains.
        robot: The robot (its joints, and its inertia for the damping's check).
    """

    def __init__(self, gains: Gains, robot: Robot) -> None:
        self.robot, self.nv = robot, robot.nv
        self.initial = gains
        self.blend: GainBlend | None = None
        self.k_d: FloatArray = np.zeros(self.nv)
        self.lam: FloatArray = np.zeros(self.nv)
        #: ``max Λ`` [1/s] now and until a running blend ends (Λ moves linearly, so that is
        #: the larger of now and the blend's end): the period's check reads it every step.
        self.max_slope = 0.0
        self.set(gains)

    def set(self, gains: Gains, blend_time: float = 0.0) -> None:
        """Make ``gains`` current; ``K_D``, ``Λ`` move to them over ``blend_time`` [s]."""
        blend_time = positive_scalar("blend_time", blend_time, allow_zero=True)
        k_d = positive_diagonal("gains.k_d", gains.k_d, self.nv)
        lam = positive_diagonal("gains.lam", gains.lam, self.nv)
        self.gains = gains
        # K_D's largest diagonal until a blend ends (λ_max(B⁻¹ K_D) grows with each K_D_i).
        self._damping_bound = np.maximum(self.k_d, k_d) if blend_time > 0.0 else k_d
        self._damping_rate: float | None = None  # λ_max(B⁻¹ K_D) [1/s], at the next step's q
        if blend_time > 0.0:
            self.blend = GainBlend((self.k_d.copy(), self.lam.copy()), (k_d, lam), blend_time)
        else:
            self.blend = None
            self.k_d, self.lam = k_d, lam
        self._update_max_slope()

    @property
    def damping_known(self) -> bool:
        """Whether :meth:`checked_period` has had a valid ``q`` for the damping's rate."""
        return self._damping_rate is not None

    def checked_period(self, dt: float, q: FloatArray) -> float:
        """``dt`` checked against ``Λ`` (:func:`checked_period`) and against the damping:
        a :class:`DivergingDamping` warning, once, if ``(λ_max(B⁻¹ K_D) + max Λ) dt >
        DIVERGING_DAMPING_STEP`` with ``B`` at the first valid ``q`` (nq,) after the gains
        are set (a light arm under heavy ``K_D`` diverges in a few steps). A warning, not
        an error: a single step off the loop (a test, an analysis) is still a valid
        evaluation of (7); and none where ``B`` is singular (a joint moving no mass)."""
        dt = checked_period(dt, self.max_slope)
        if self._damping_rate is None:
            if not valid_configuration(self.robot.model, q):
                return dt  # (the step's input checks name it)
            try:
                rate = damping_rate(self.robot, q, self._damping_bound)
            except (ModelError, np.linalg.LinAlgError):
                rate = 0.0  # (B singular: no rate to check, the plant names the joint)
            self._damping_rate, self._damping_warned = rate, False
        rate = self._damping_rate + self.max_slope  # (max Λ up to a blend's end)
        if rate * dt > DIVERGING_DAMPING_STEP and not self._damping_warned:
            self._damping_warned = True  # (once per gains and period: a jitter moves dt)
            warnings.warn(
                f"gains.k_d = {self._damping_bound} {_damping_unit(self.robot)} is too heavy for "
                f"{self.robot.name} at dt = {dt:g} s: λ_max(B⁻¹ K_D) + Λ = {rate:.3g} /s at "
                f"the first step's q, so (λ + Λ) dt = {rate * dt:.3g} > "
                f"{DIVERGING_DAMPING_STEP:g}: the errors grow each period in a closed loop "
                f"(dt <= {DIVERGING_DAMPING_STEP / rate:.3g} s needed; Gains.for_robot sizes "
                "K_D to the arm)",
                DivergingDamping,
                stacklevel=4,
            )
        return dt

    def advance(self, dt: float) -> None:
        """Advance a running blend by ``dt`` [s], once ``Λ dt`` is checked at the Λ of that
        step and up to the blend's end (:func:`checked_period`)."""
        assert self.blend is not None
        dt = positive_scalar("dt", dt)
        self.k_d, self.lam, finished = self.blend.advance(checked_period(dt, self.slope_after(dt)))
        if finished:
            self.blend = None
        self._update_max_slope()

    def slope_after(self, dt: float) -> float:
        """``max Λ`` [1/s] from the step of ``dt`` [s] on (the blend not advanced)."""
        if self.blend is None:
            return self.max_slope
        _, lam, finished = self.blend.at(self.blend.elapsed + dt)
        return float(lam.max()) if finished else max(float(lam.max()), self.max_slope_end)

    @property
    def max_slope_end(self) -> float:
        """``max Λ`` [1/s] at the running blend's end (or now, with none)."""
        return float((self.lam if self.blend is None else self.blend.end[1]).max())

    def _update_max_slope(self) -> None:
        self.max_slope = max(float(self.lam.max()), self.max_slope_end)

    @property
    def changed(self) -> bool:
        """Whether the gains differ from the initial ones or are still blending."""
        return self.gains is not self.initial or self.blend is not None


def _damping_unit(robot: Robot) -> str:
    """``K_D``'s unit: N m s/rad, and N s/m on the prismatic joints (named by index)."""
    sliders = [i for i, prismatic in enumerate(robot.prismatic) if prismatic]
    if not sliders:
        return "N m s/rad"
    return f"N m s/rad (N s/m on the prismatic joint{'s' if len(sliders) > 1 else ''} {sliders})"
