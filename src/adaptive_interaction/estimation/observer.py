"""Generalized-momentum observer (De Luca): a sensorless wrench estimator.

A baseline beside :class:`~adaptive_interaction.control.controller.AdaptiveInteractionController`:
it needs the robot's model (no adaptation) and the applied torque, and estimates the
contact wrench from the joint measurements alone.

With the plant (1), ``B(q) q̈ + C(q,q̇) q̇ + F q̇ + F_c s(q̇) + g(q) = u − Jᵀ(q) h``, and
``Ḃ = C + Cᵀ``, the generalized momentum ``p = B(q) q̇`` obeys::

    ṗ = u + Cᵀ(q,q̇) q̇ − g(q) − F q̇ − F_c s(q̇) − Jᵀ h  =  β(q, q̇, u) + τ_ext,

where ``τ_ext = −Jᵀ h`` is the joint torque of the environment on the robot. The residual::

    r(t) = K_O ( p(t) − p(0) − ∫₀ᵗ (β + r) ds )                                (O1)

then follows ``ṙ = K_O (τ_ext − r)``: a first-order low-pass filter of ``τ_ext`` with time
constant ``1 / K_O`` per joint, needing neither ``q̈`` nor a force sensor. The wrench follows
by least squares over the estimated components ``S`` (``n_S ≤ nv`` of them)::

    (S J)ᵀ ĥ_S = −r    →    ĥ_S = −((S J)ᵀ)⁺ r                                  (O2)

(O2) needs ``S J`` of full row rank: near a singularity the solve amplifies ``r`` (and its
errors) by ``1 / σ_min(S J)``, and at one it returns the minimum-norm solution. A moment
that is not estimated (a payload's offset weight, a contact torque) is aliased into the
estimated components.

``h`` and ``ĥ`` are the wrench the robot exerts **on** the environment at the tip frame's
origin, world-aligned axes (``pin.LOCAL_WORLD_ALIGNED``), ordered ``[f; m]`` [N, N m], as
everywhere in the library. ``F = diag(model.damping)`` [N m s/rad] and
``F_c = diag(model.friction)`` [N m] with ``s(q̇) = tanh(q̇ / v_c)`` are the plant's friction
(:class:`~adaptive_interaction.simulation.PinocchioPlant`); ``B`` includes ``model.armature``.

Discretisation: the integral of (O1) is taken with the trapezoidal rule, the torque being
held over each step (zero-order hold, as the control loop applies it, so ``∫ u`` is exact),
which gives the bilinear (Tustin) form of the filter, see :meth:`MomentumObserver.update`.
Compared with explicit Euler at the same cost (``φ = β − u`` of the previous sample is kept)
it (i) has a local error ``O(dt³)`` instead of ``O(dt²)``, so the free-motion error of ``r``
is ``≲ dt²/12 · max |φ̈|`` instead of ``≈ dt/2 · |φ̇|`` (Panda, fast free motion at 1 kHz:
1.5e-4 against 6e-2 N m); (ii) recovers a constant ``τ_ext`` exactly at rest, whatever
``dt``; (iii) is stable for every ``K_O dt > 0`` (the pole ``(1 − K_O dt/2)/(1 + K_O dt/2)``
lies in ``(−1, 1)``) and free of sign-alternating ringing for ``K_O dt ≤ 2``, the bound the
observer enforces. Explicit Euler's pole ``1 − K_O dt`` rings beyond ``K_O dt = 1`` and
diverges beyond 2.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import FloatArray, SetOnce, positive_diagonal, positive_scalar, vector
from ..dynamics.wrench import wrench_indices
from ..errors import AdaptiveInteractionError, InvalidArgument
from ..robot import Robot
from .momentum import MomentumDynamics

#: Largest ``K_O dt`` accepted: beyond it the discrete filter's pole is negative.
MAX_GAIN_STEP = 2.0

_FLOAT64 = np.dtype(np.float64)


class MomentumObserver:
    """Generalized-momentum residual (O1) and the wrench estimate (O2).

    Args:
        robot: The robot (tip frame, default wrench components, sizes).
        gain: ``K_O``, the observer gain [1/s], a positive scalar or shape (nv,): the
            residual filters ``τ_ext`` with time constant ``1 / K_O`` per joint. Larger is
            faster and passes more measurement noise; ``K_O dt ≤ 2`` is required.
        wrench: Estimated wrench components, names from ``"fx" "fy" "fz" "mx" "my" "mz"``
            (world-aligned, at the tip frame), at most ``nv`` of them. Default: the robot's.
        model: The nominal model the observer believes (mass, inertia, friction, armature,
            gravity); default ``robot.model``. A model with other inertial parameters
            (e.g. ``robot.with_payload(...).model``) shows how model error biases ``ĥ``:
            at rest the bias is the unmodelled gravity load, seen as a wrench.
        coulomb_velocity: Velocity scale ``v_c`` of the smooth Coulomb sign
            ``tanh(q̇ / v_c)`` [rad/s], > 0, one or one per DOF (nv,); match the plant's
            (default 0.01, as :class:`~adaptive_interaction.simulation.PinocchioPlant`;
            a simulation passes its plant's).

    Use: :meth:`reset` at the initial state, then :meth:`update` once per control period,
    after the torque has been applied for that period::

        observer.reset(q0, dq0)
        for k in range(n):
            tau = ...                              # torque applied over [t_k, t_k+1]
            plant.step(tau, dt)
            h_hat = observer.update(plant.q, plant.dq, tau, dt)   # estimate at t_k+1

    In a loop that measures at the top of each period, pass the *previous* period's torque
    with the fresh measurement. :meth:`update` works in preallocated buffers; the only
    temporaries are Pinocchio's returned arrays, two small index gathers and the
    least-squares solve of (O2) (about 40 % of the ~30 µs a step costs).

    Raises:
        InvalidArgument: ``robot`` is not a :class:`Robot`; ``gain`` is not positive or has
            the wrong shape; a component name is unknown or repeated, or more than ``nv``
            components are asked; ``model`` does not match the robot (sizes, tip frame).
        NonFiniteValue: ``gain`` holds NaN or infinity.
    """

    #: Set once: the Coulomb columns' scale is derived from it when it is made.
    coulomb_velocity = SetOnce()

    def __init__(
        self,
        robot: Robot,
        gain: float | ArrayLike = 50.0,
        wrench: tuple[str, ...] | None = None,
        model: pin.Model | None = None,
        *,
        coulomb_velocity: float | FloatArray = 0.01,
    ) -> None:
        if not isinstance(robot, Robot):
            raise InvalidArgument("robot", "an adaptive_interaction Robot", type(robot).__name__)
        self.robot = robot
        nominal = _nominal_model(robot, model)
        tip = robot.tip_frame_id
        self.model: pin.Model = nominal
        self.data: pin.Data = nominal.createData()  # (the tip Jacobian of O2)
        nv = int(nominal.nv)
        self.nv = nv
        self.wrench_indices: tuple[int, ...] = wrench_indices(
            robot.wrench if wrench is None else wrench  # checked before it is iterated
        )
        self.wrench: tuple[str, ...] = tuple(robot.wrench if wrench is None else wrench)
        if len(self.wrench_indices) > nv:
            raise InvalidArgument(
                "wrench",
                f"at most nv = {nv} components (S J must have full row rank)",
                repr(self.wrench),
            )
        self._index_list = list(self.wrench_indices)
        self._tip = tip
        self._gain = positive_diagonal("gain", gain, nv).copy()
        self._max_gain = float(np.max(self._gain))
        self.coulomb_velocity = (
            positive_scalar("coulomb_velocity", coulomb_velocity)
            if np.ndim(coulomb_velocity) == 0
            else positive_diagonal("coulomb_velocity", coulomb_velocity, nv)
        )
        self._momentum_and_phi = MomentumDynamics(nominal, self.coulomb_velocity).write
        self._shapes = ((nominal.nq,), (nv,), (nv,))

        # State: `_offset` = p(0) + ∫₀^t_k (β + r) ds, `_phi` = β − u at the last sample.
        self._offset = np.zeros(nv)
        self._phi = np.zeros(nv)
        self._residual = np.zeros(nv)
        self._h_hat = np.zeros(6)
        self._initialized = False
        self._last_dt = math.nan
        # Work buffers.
        self._momentum = np.zeros(nv)
        self._phi_next = np.zeros(nv)
        self._increment = np.zeros(nv)
        self._tmp = np.zeros(nv)
        self._half_gain_dt = np.zeros(nv)
        self._denominator = np.zeros(nv)
        self._rhs = np.zeros(nv)

    # ------------------------------------------------------------------ state
    @property
    def gain(self) -> FloatArray:
        """``K_O`` per joint [1/s], shape (nv,) (a copy)."""
        return self._gain.copy()

    @property
    def residual(self) -> FloatArray:
        """Residual ``r`` of (O1), the filtered estimate of ``τ_ext = −Jᵀ h``, shape (nv,)
        [N m] (a copy)."""
        return self._residual.copy()

    @property
    def h_hat(self) -> FloatArray:
        """Estimated wrench ``ĥ`` on the environment (O2), world-aligned ``[f; m]``, shape (6,),
        zero in the components that are not estimated [N, N m] (a copy)."""
        return self._h_hat.copy()

    def reset(self, q: ArrayLike, dq: ArrayLike) -> None:
        """Start observing at the state ``(q, q̇)``: ``p(0) = B(q) q̇``, ``∫ = 0``, ``r = 0``.

        Args:
            q: Configuration, shape (nq,) [rad, m].
            dq: Velocity, shape (nv,) [rad/s, m/s] (tangent space).

        Raises:
            InvalidArgument: Wrong shape or type.
            NonFiniteValue: An input holds NaN or infinity.
        """
        q_vec = vector("q", q, self.model.nq)
        dq_vec = vector("dq", dq, self.nv)
        self._momentum_and_phi(q_vec, dq_vec, self._offset, self._phi)
        self._residual[:] = 0.0
        self._h_hat[:] = 0.0
        self._initialized = True

    # ------------------------------------------------------------------ step
    def update(self, q: ArrayLike, dq: ArrayLike, tau: ArrayLike, dt: float) -> FloatArray:
        """Advance the observer over one control period and return the wrench estimate.

        Args:
            q: Configuration at the end of the period, shape (nq,) [rad, m].
            dq: Velocity at the end of the period, shape (nv,) [rad/s, m/s].
            tau: Torque ``u`` applied over the period (held constant), shape (nv,) [N m].
            dt: Length of the period [s], > 0, with ``K_O dt ≤ 2``.

        Returns:
            ``ĥ`` at the end of the period, shape (6,) [N, N m], zero where not estimated;
            an internal buffer that the next call overwrites (copy it to keep it, or read
            :attr:`h_hat`).

        Raises:
            AdaptiveInteractionError: :meth:`reset` was never called.
            InvalidArgument: Wrong shape or type, ``dt <= 0`` or ``max(K_O) dt > 2``.
            NonFiniteValue: An input holds NaN or infinity (the state is unchanged).

        With ``φ = Cᵀ q̇ − g − F q̇ − F_c s(q̇)`` (so ``β = u + φ``) at the samples ``k`` and
        ``k+1``, the trapezoidal rule on (O1), implicit in ``r_{k+1}``, reads::

            I_{k+1} = I_k + dt u + dt/2 (φ_k + φ_{k+1}) + dt/2 (r_k + r_{k+1})
            r_{k+1} = K_O (p_{k+1} − p(0) − I_{k+1})
                    = K_O (p_{k+1} − p(0) − I_k − dt u − dt/2 (φ_k + φ_{k+1} + r_k))
                      / (1 + K_O dt / 2)

        (``u`` enters exactly: it is constant over the period). In terms of ``τ_ext`` this
        is the bilinear transform of ``ṙ = K_O (τ_ext − r)``.
        """
        if not self._initialized:
            raise AdaptiveInteractionError(
                "update: the observer has no initial state; call reset(q, dq) first"
            )
        q_vec, dq_vec, tau_vec = self._checked(q, dq, tau)
        if not (type(dt) is float and dt == self._last_dt):
            dt = positive_scalar("dt", dt)
            if self._max_gain * dt > MAX_GAIN_STEP:
                raise InvalidArgument(
                    "dt",
                    f"max(gain) · dt <= {MAX_GAIN_STEP:g}, i.e. dt <= "
                    f"{MAX_GAIN_STEP / self._max_gain:.6g} s for gain {self._max_gain:g} 1/s",
                    dt,
                )
            np.multiply(self._gain, 0.5 * dt, out=self._half_gain_dt)
            np.add(self._half_gain_dt, 1.0, out=self._denominator)
            self._last_dt = dt
        half_dt = 0.5 * dt

        p, phi_next = self._momentum, self._phi_next
        self._momentum_and_phi(q_vec, dq_vec, p, phi_next)
        # increment = dt u + dt/2 (φ_k + φ_{k+1}) + dt/2 r_k  (everything known of I_{k+1} − I_k)
        increment = self._increment
        np.add(self._phi, phi_next, out=increment)
        increment += self._residual
        increment *= half_dt
        np.multiply(tau_vec, dt, out=self._tmp)
        increment += self._tmp
        rhs = self._rhs
        np.subtract(p, self._offset, out=rhs)
        rhs -= increment
        rhs *= self._gain
        residual = self._residual
        np.divide(rhs, self._denominator, out=residual)  # r_{k+1}
        # Commit: I_{k+1} = I_k + increment + dt/2 r_{k+1}.
        self._offset += increment
        np.multiply(residual, half_dt, out=self._tmp)
        self._offset += self._tmp
        self._phi, self._phi_next = phi_next, self._phi

        J = pin.computeFrameJacobian(
            self.model, self.data, q_vec, self._tip, pin.LOCAL_WORLD_ALIGNED
        )
        np.negative(residual, out=self._tmp)
        # Least squares of (S J)ᵀ ĥ_S = −r by its normal equations (an r × r solve, r ≤ 6:
        # 6 µs against lstsq's 12 µs on 3 × 7); lstsq where S J Jᵀ Sᵀ is singular.
        JS = J[self._index_list]
        try:
            solution = np.linalg.solve(JS @ JS.T, JS @ self._tmp)
            singular = not bool(np.all(np.isfinite(solution)))
        except np.linalg.LinAlgError:
            singular = True
        if singular:  # at a singularity (18): the minimum-norm least-squares estimate
            solution = np.linalg.lstsq(JS.T, self._tmp, rcond=None)[0]
        self._h_hat[self._index_list] = solution  # (O2)
        return self._h_hat

    def _checked(
        self, q: ArrayLike, dq: ArrayLike, tau: ArrayLike
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The inputs as finite float64 vectors (a fast path for well-formed arrays)."""
        if (
            isinstance(q, np.ndarray)
            and isinstance(dq, np.ndarray)
            and isinstance(tau, np.ndarray)
            and (q.shape, dq.shape, tau.shape) == self._shapes
            and q.dtype == dq.dtype == tau.dtype == _FLOAT64
            and math.isfinite(float(np.dot(q, q) + np.dot(dq, dq) + np.dot(tau, tau)))
        ):
            return q, dq, tau
        # Slow path: names the offending argument (or accepts finite values whose squares
        # overflowed the fast check).
        return (
            vector("q", q, self.model.nq),
            vector("dq", dq, self.nv),
            vector("tau", tau, self.nv),
        )


def _nominal_model(robot: Robot, model: pin.Model | None) -> pin.Model:
    """The observer's model: ``model`` (default the robot's), checked to be the robot's
    sizes with its tip frame at the robot's index."""
    nominal = robot.model if model is None else model
    if not isinstance(nominal, pin.Model):
        raise InvalidArgument("model", "a pinocchio.Model", type(nominal).__name__)
    if (nominal.nq, nominal.nv) != (robot.nq, robot.nv):
        raise InvalidArgument(
            "model",
            f"a model of the robot's sizes (nq, nv) = ({robot.nq}, {robot.nv})",
            f"(nq, nv) = ({nominal.nq}, {nominal.nv})",
        )
    tip = robot.tip_frame_id
    if tip >= nominal.nframes or nominal.frames[tip].name != robot.tip_frame:
        raise InvalidArgument(
            "model",
            f"a model whose frame {tip} is the robot's tip frame {robot.tip_frame!r}",
            "a model with other frames",
        )
    return nominal
