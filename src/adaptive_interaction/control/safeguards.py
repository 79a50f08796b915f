"""Estimator safeguards: what a user asks for, and the limits a controller builds from it.

The laws (8) and (15) are pure integrators of ``Y_aᵀ σ``: on the exact model and with
exact measurements the Lyapunov argument (9)–(10) bounds everything, but noise, delay,
unmodelled dynamics or a saturated actuator feed them a ``σ`` that is not caused by
parameter error, and the estimates drift. The classical remedies of robust adaptive
control (Ioannou & Sun, *Robust Adaptive Control*, ch. 8) are available here, each
optional; the defaults (:class:`Safeguards` ``()``) change nothing, so the paper's
behaviour is kept unless they are asked for. Each is one limit of :mod:`.limits`
(:func:`limits_of` builds them): a parameter box and wrench balls (projection), a dead
zone, leakage (σ-modification) and a torque limit (saturation, adaptation paused).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import FloatArray, positive_scalar
from ..dynamics.regressor import Regressor
from ..errors import InvalidArgument
from .limits import DeadZone, Leakage, Limit, Limits, ParameterBox, TorqueLimit, WrenchBall


@dataclass(frozen=True)
class Safeguards:
    """Optional safeguards of the estimation laws (all off by default).

    Attributes:
        max_force: Bound on ``‖ĥ_f‖`` (the estimated force components) [N], or ``None``.
        max_moment: Bound on ``‖ĥ_m‖`` (the estimated moment components) [N m], or ``None``.
        parameter_lower: Lower bounds on ``π̂``, shape (n_params,) (``-inf`` for none), or
            ``None``.
        parameter_upper: Upper bounds on ``π̂``, shape (n_params,) (``inf`` for none), or
            ``None``.
        dead_zone: No adaptation while ``‖σ‖₂ <`` this [rad/s], >= 0.
        leakage: σ-modification rate ``ρ`` [1/s], >= 0: the adapting estimates decay toward
            their initial values at this rate.
        torque_limit: ``|u_i| ≤ torque_limit_i`` [N m], shape () or (nv,), or ``None``;
            adaptation pauses on saturated steps.
    """

    max_force: float | None = None
    max_moment: float | None = None
    parameter_lower: ArrayLike | None = None
    parameter_upper: ArrayLike | None = None
    dead_zone: float = 0.0
    leakage: float = 0.0
    torque_limit: ArrayLike | None = None

    def __post_init__(self) -> None:
        for name in ("max_force", "max_moment"):
            if getattr(self, name) is not None:
                positive_scalar(f"safeguards.{name}", getattr(self, name))
        positive_scalar("safeguards.dead_zone", self.dead_zone, allow_zero=True)
        positive_scalar("safeguards.leakage", self.leakage, allow_zero=True)
        for name in ("parameter_lower", "parameter_upper", "torque_limit"):
            value = getattr(self, name)
            if value is None:
                continue
            try:  # (True as 1, or the text "5", are refused)
                if isinstance(value, bool) or np.asarray(value).dtype.kind in "cbUS":
                    raise TypeError(type(value).__name__)
                array = np.array(value, dtype=float)
            except (TypeError, ValueError) as error:
                raise InvalidArgument(f"safeguards.{name}", "a real array", repr(value)) from error
            if array.ndim > 1 or np.any(np.isnan(array)):
                raise InvalidArgument(
                    f"safeguards.{name}", "a scalar or 1-D array without NaN", array
                )
            if name == "torque_limit" and (array.size == 0 or np.any(array <= 0)):
                raise InvalidArgument(f"safeguards.{name}", "strictly positive limits", array)
            array.flags.writeable = False
            object.__setattr__(self, name, array)
        lower, upper = self.parameter_lower, self.parameter_upper
        if lower is not None and upper is not None:
            lower_array, upper_array = np.asarray(lower), np.asarray(upper)
            if lower_array.ndim and upper_array.ndim and lower_array.shape != upper_array.shape:
                raise InvalidArgument(
                    "safeguards.parameter_upper",
                    f"a scalar or the lower bounds' shape {lower_array.shape}",
                    f"shape {upper_array.shape}",
                )
            below = np.flatnonzero(
                np.broadcast_to(
                    lower_array > upper_array,
                    np.broadcast_shapes(lower_array.shape, upper_array.shape),
                )
            )
            if below.size:
                raise InvalidArgument(
                    "safeguards.parameter_upper",
                    "bounds >= the lower bounds",
                    f"upper < lower at entries {below.tolist()}",
                )

    @property
    def active(self) -> bool:
        """Whether any safeguard is on."""
        return any(
            (
                self.max_force is not None,
                self.max_moment is not None,
                self.parameter_lower is not None,
                self.parameter_upper is not None,
                self.dead_zone > 0.0,
                self.leakage > 0.0,
                self.torque_limit is not None,
            )
        )

    def in_box(self, parameters: ArrayLike) -> FloatArray:
        """``parameters`` (n_params,) projected onto the parameter box (as law (8) would
        at its next step; unchanged without a box)."""
        low = -np.inf if self.parameter_lower is None else self.parameter_lower
        high = np.inf if self.parameter_upper is None else self.parameter_upper
        return np.minimum(np.maximum(np.asarray(parameters, dtype=float), low), high)

    def toward(self, current: ArrayLike, target: ArrayLike) -> FloatArray:
        """The point of the segment from ``current`` to ``target`` (n_params,) nearest
        ``target`` inside the parameter box (``current`` if it is outside). Where both ends
        are physically consistent so is it, which projecting ``target`` alone does not
        keep: the consistent parameters form a convex set (a positive-definite
        pseudo-inertia per body, nonnegative friction and armature)."""
        start = np.asarray(current, dtype=float)
        step = np.asarray(target, dtype=float) - start
        low = -np.inf if self.parameter_lower is None else self.parameter_lower
        high = np.inf if self.parameter_upper is None else self.parameter_upper
        with np.errstate(divide="ignore", invalid="ignore"):
            room = np.where(step > 0, (high - start) / step, (low - start) / step)
        room = np.where(step == 0, np.inf, room)
        fraction = float(np.clip(np.min(room, initial=1.0), 0.0, 1.0))
        result: FloatArray = start + fraction * step
        return result

    @classmethod
    def recommended(
        cls,
        regressor: Regressor,
        max_force: float = 100.0,
        factor: float = 3.0,
        payload: float = 2.0,
        dead_zone: float = 0.0,
        leakage: float = 0.0,
        torque_limits: bool = True,
    ) -> Safeguards:
        """Safeguards sized from the robot's URDF.

        The parameter box: each link's mass in ``[m/factor, factor m + payload]`` (masses stay
        positive); its first moments within ``±(factor m + payload) · ℓ``, its products of
        inertia within ``±(factor m + payload) · ℓ²`` and its moments of inertia within
        ``[0, (factor m + payload) · ℓ²]``, with ``ℓ`` the distance from the base to the
        farthest joint plus 0.2 m (a payload cannot sit farther than the arm reaches); the
        friction and rotor-inertia entries in ``[0, factor · value]`` (or ``[0, 1]`` where
        the URDF gives 0). The torque limit is the URDF's ``effort`` (joints without one,
        effort 0 or inf, are unlimited).

        Args:
            regressor: The controller's regressor (its URDF parameters set the box).
            max_force: Bound on the estimated force [N], > 0 (and on the moment, times
                ``ℓ``) [N m].
            factor: Allowed ratio to the URDF values, > 1.
            payload: Largest payload the box must admit [kg], >= 0.
            dead_zone, leakage: As in :class:`Safeguards`.
            torque_limits: Saturate at the URDF's effort limits.
        """
        if not isinstance(regressor, Regressor):
            raise InvalidArgument(
                "regressor", "an adaptive_interaction.Regressor", type(regressor).__name__
            )
        if regressor.base is not None:
            raise InvalidArgument(
                "regressor",
                "a full-parameter Regressor (the box is per body; base parameters mix bodies)",
                "a base-parameter regressor",
            )
        max_force = positive_scalar("max_force", max_force)
        factor = positive_scalar("factor", factor)
        if factor <= 1.0:
            raise InvalidArgument("factor", "a number > 1", factor)
        payload = positive_scalar("payload", payload, allow_zero=True)
        if not isinstance(torque_limits, bool):
            raise InvalidArgument("torque_limits", "True or False", repr(torque_limits))
        model = regressor.model
        data = model.createData()
        pin.forwardKinematics(model, data, pin.neutral(model))
        reach = max(float(np.linalg.norm(data.oMi[j].translation)) for j in range(model.njoints))
        length = reach + 0.2
        true = regressor.true_parameters()
        lower = np.full(regressor.n_params, -np.inf)
        upper = np.full(regressor.n_params, np.inf)
        # Per body [m, mc (3), Ixx, Ixy, Iyy, Ixz, Iyz, Izz]: the diagonal inertias (4, 6, 9)
        # are positive, every entry is bounded by the heaviest body spread at the reach.
        diagonal = np.zeros(10, dtype=bool)
        diagonal[[4, 6, 9]] = True
        for body in range(regressor.n_inertial // 10):
            block = slice(10 * body, 10 * body + 10)
            mass = float(true[10 * body])
            heaviest = factor * mass + payload
            bound = np.r_[heaviest, np.full(3, heaviest * length), np.full(6, heaviest * length**2)]
            upper[block] = bound
            lower[block] = np.where(diagonal, 0.0, -bound)
            lower[10 * body] = mass / factor
        joint = true[regressor.n_inertial :]
        lower[regressor.n_inertial :] = 0.0
        upper[regressor.n_inertial :] = np.where(joint > 0, factor * joint, 1.0)
        limit: FloatArray | None = None
        if torque_limits:
            effort = np.asarray(model.effortLimit, dtype=float)
            effort = np.where((effort > 0) & np.isfinite(effort), effort, np.inf)
            limit = effort if np.any(np.isfinite(effort)) else None
        return cls(
            max_force=max_force,
            max_moment=max_force * length,
            parameter_lower=lower,
            parameter_upper=upper,
            dead_zone=dead_zone,
            leakage=leakage,
            torque_limit=limit,
        )


def limits_of(
    settings: Safeguards,
    parameter_names: tuple[str, ...],
    wrench: tuple[str, ...],
    nv: int,
    initial_estimates: FloatArray,
) -> Limits:
    """The :class:`~.limits.Limits` of ``settings`` for one controller (empty when none is
    on), in the order a step meets them: dead zone, leakage, box, wrench balls, torque.

    Args:
        settings: The :class:`Safeguards`.
        parameter_names: Names of ``π̂``'s entries, length p (for messages).
        wrench: Names of the estimated wrench components, length r.
        nv: Number of joints (the torque's size).
        initial_estimates: ``[π̂(0); ĥ(0)]``, shape (p + r,): the leakage's reference.

    Raises:
        InvalidArgument: A bound of the wrong shape, or ``π̂(0)`` outside the box.
    """
    p = len(parameter_names)
    limits: list[Limit] = []
    if settings.dead_zone > 0.0:
        limits.append(DeadZone(settings.dead_zone))
    if settings.leakage > 0.0:
        limits.append(Leakage(settings.leakage, len(initial_estimates)))
    if settings.parameter_lower is not None or settings.parameter_upper is not None:
        lower = _bounds("parameter_lower", settings.parameter_lower, p, -math.inf)
        upper = _bounds("parameter_upper", settings.parameter_upper, p, math.inf)
        limits.append(ParameterBox(lower, upper, parameter_names))
    limits.extend(_wrench_balls(wrench, settings))
    if settings.torque_limit is not None:
        limits.append(TorqueLimit(_bounds("torque_limit", settings.torque_limit, nv, math.inf)))
    composed = Limits(limits, initial_estimates)
    composed.check_inside("initial_parameters", initial_estimates[:p])
    composed.check_wrench_inside("initial_wrench", initial_estimates[p:])
    return composed


def _bounds(name: str, value: ArrayLike | None, size: int, fill: float) -> FloatArray:
    """``value`` as a read-only (size,) array (a limit derives lists from it once)."""
    if value is None:
        array = np.full(size, fill)
    elif np.ndim(value) == 0:
        array = np.full(size, float(np.asarray(value, dtype=float)))
    else:
        array = np.array(value, dtype=float)
        if array.shape != (size,):
            raise InvalidArgument(
                f"safeguards.{name}", f"a scalar or shape ({size},)", f"shape {array.shape}"
            )
    array.flags.writeable = False
    return array


def _wrench_balls(wrench: tuple[str, ...], settings: Safeguards) -> list[WrenchBall]:
    """The balls of ``ĥ``'s force and moment parts, rows as a slice when contiguous."""
    balls: list[WrenchBall] = []
    for prefix, bound in (("f", settings.max_force), ("m", settings.max_moment)):
        rows = [i for i, name in enumerate(wrench) if name.startswith(prefix)]
        if bound is not None and rows:
            contiguous = rows == list(range(rows[0], rows[0] + len(rows)))
            balls.append(WrenchBall(slice(rows[0], rows[-1] + 1) if contiguous else rows, bound))
    return balls
