"""The outer force loop (eq. 19): integral regulation of the *estimated* normal force.

``δx_n(t) = k_f ∫ (h_d − n·ĥ) dt`` shifts the Cartesian reference along the contact normal
``n``; tangential motion is untouched.

Against a surface of (effective) stiffness ``k`` the loop closes, quasi-statically
(``f = k (δx_n − c)``), with the pole ``k k_f``: a gain tuned to one stiffness is sluggish on
a softer surface and oscillates on a stiffer one (20× stiffer: a pole 20× faster than the
estimator and the arm can follow). An optional damping on the estimated force rate,
``δẋ_n = k_f (h_d − n·ĥ) − k_v n·ĥ̇``, gives ``ḟ (1 + k k_v) = k k_f (h_d − f)``: the pole
``k k_f / (1 + k k_v)`` grows with ``k`` on soft surfaces and saturates at ``k_f / k_v`` on
stiff ones, so no surface, however stiff, makes the loop faster than ``k_f / k_v``
(:data:`~adaptive_interaction.scenarios.table.TABLE_FORCE_BANDWIDTH`). ``k_v = 0`` is the paper's
eq. (19). The shift is bounded (``|δx_n| ≤ max_shift``) with conditional integration as
anti-windup: at the bound the integrator stops while the error pushes further out.
"""

from __future__ import annotations

import math

import numpy as np

from .._validation import FloatArray, PositiveNumber, positive_scalar, unit_vector, vector
from ..errors import InvalidArgument, NonFiniteValue


class ForceLoop:
    """Integral force regulator along the contact normal (eq. 19).

    Args:
        normal: Unit normal into the surface, shape (3,) (the ``n`` of eq. 6). The
            attribute may be reassigned between updates: on an unknown surface the
            schedule sets it to the estimate ``n̂`` every period
            (:class:`~adaptive_interaction.control.NormalEstimator`).
        desired_force: ``h_d``, desired normal force [N], >= 0.
        gain: ``k_f`` [m/(N s)], > 0: shift rate per newton of force error.
        max_shift: Bound on ``|δx_n|`` [m], > 0 (anti-windup).
        rate_gain: ``k_v`` [m/N], >= 0: damping on the estimated force rate (module
            docstring); 0: the paper's eq. (19).

    Attributes:
        shift: ``δx_n`` [m].
        shift_rate: ``δẋ_n`` [m/s].
        shift_acceleration: ``δẍ_n ≈ −k_f n·ĥ̇`` [m/s²] (zero while saturated; the rate
            damping's ``−k_v n·ĥ̈`` is left out: ``ĥ̈`` is not measured, and the term is
            only the reference's feed-forward acceleration).
    """

    #: ``h_d`` [N] >= 0, ``k_f`` [m/(N s)] > 0, ``|δx_n|``'s bound [m] > 0, ``k_v`` [m/N] >= 0:
    #: checked whenever they are set, as by the constructor.
    desired_force = PositiveNumber(allow_zero=True)
    gain = PositiveNumber()
    max_shift = PositiveNumber()
    rate_gain = PositiveNumber(allow_zero=True)
    _desired_force: float  # (their stored values, read directly by update)
    _gain: float
    _max_shift: float
    _rate_gain: float

    def __init__(
        self,
        normal: FloatArray,
        desired_force: float,
        gain: float,
        max_shift: float,
        rate_gain: float = 0.0,
    ) -> None:
        self.rate_gain = rate_gain
        self.normal = unit_vector("normal", normal)
        self.desired_force = desired_force
        self.gain = gain
        self.max_shift = max_shift
        self.reset()

    @property
    def normal(self) -> FloatArray:
        """``n``, unit (3,): reassigned with a unit vector (within 1e-9)."""
        return self._normal

    @normal.setter
    def normal(self, value: FloatArray) -> None:
        fast = isinstance(value, np.ndarray) and value.shape == (3,) and value.dtype == np.float64
        normal = value if fast else vector("normal", value, 3)
        n0, n1, n2 = normal.tolist()  # (floats: the schedule sets n̂ every period)
        if not abs(math.sqrt(n0 * n0 + n1 * n1 + n2 * n2) - 1.0) <= 1e-9:  # (NaN fails too)
            raise InvalidArgument("normal", "a finite unit 3-vector", normal)
        self._normal = normal

    def reset(self, shift: float = 0.0) -> None:
        """Set the shift (default zero) at rest."""
        if (
            isinstance(shift, bool)
            or not isinstance(shift, (int, float))
            or not (abs(shift) <= self.max_shift)
        ):
            raise InvalidArgument("shift", f"a number within ±{self.max_shift} m", repr(shift))
        self.shift = float(shift)
        self.shift_rate = 0.0
        self.shift_acceleration = 0.0

    def normal_force(self, wrench: FloatArray, name: str = "wrench") -> float:
        """Normal component ``n·f`` of a wrench ``[f; m]`` [N] (``name``: the argument an
        error names)."""
        if not (isinstance(wrench, np.ndarray) and wrench.shape == (6,)):
            wrench = vector(name, wrench, 6)
        n0, n1, n2 = self._normal.tolist()  # Python floats: NumPy scalars cost ~10× more
        f0, f1, f2, _, _, _ = wrench.tolist()
        return float(n0 * f0 + n1 * f1 + n2 * f2)

    def update(
        self,
        h_hat: FloatArray,
        h_hat_rate: FloatArray,
        dt: float,
    ) -> float:
        """Advance the integrator by ``dt`` with the current estimate; return the shift [m].

        Args:
            h_hat: Estimated wrench ``ĥ`` (6,) [N, N m].
            h_hat_rate: Its rate ``ĥ̇`` (6,) [N/s], for the shift's acceleration.
            dt: Step [s].
        """
        if not (isinstance(dt, float) and 0.0 < dt < math.inf):
            dt = positive_scalar("dt", dt)
        force = self.normal_force(h_hat, "h_hat")
        force_rate = self.normal_force(h_hat_rate, "h_hat_rate")
        if not (math.isfinite(force) and math.isfinite(force_rate)):
            raise NonFiniteValue("h_hat", "finite wrenches", f"{h_hat}, rate {h_hat_rate}")
        gain, bound = self._gain, self._max_shift
        rate = gain * (self._desired_force - force) - self._rate_gain * force_rate
        acceleration = -gain * force_rate
        shift = self.shift + rate * dt
        if shift > bound or shift < -bound:
            shift = max(-bound, min(bound, shift))
            rate = acceleration = 0.0
        self.shift, self.shift_rate, self.shift_acceleration = shift, rate, acceleration
        return shift

    def approach(self, speed: float, dt: float, ramp_time: float = 0.2) -> float:
        """Guarded move out of contact: the shift grows along ``n`` at ``speed`` [m/s],
        reached with constant acceleration over ``ramp_time`` [s] (a velocity step would
        be a tracking error, which the wrench estimate reads as a force); bounded like
        :meth:`update`. Returns the shift [m]; the force loop continues from it."""
        for name, value in (("dt", dt), ("speed", speed), ("ramp_time", ramp_time)):
            if not (isinstance(value, float) and 0.0 < value < math.inf):
                positive_scalar(name, value)
        dt, speed, ramp_time = float(dt), float(speed), float(ramp_time)
        acceleration = speed / ramp_time
        rate = min(speed, max(0.0, self.shift_rate) + acceleration * dt)
        acceleration = (rate - self.shift_rate) / dt
        shift = self.shift + rate * dt
        if shift > self.max_shift:
            shift, rate, acceleration = self.max_shift, 0.0, 0.0
        self.shift, self.shift_rate, self.shift_acceleration = shift, rate, acceleration
        return shift
