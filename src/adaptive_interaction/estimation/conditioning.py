"""Identification samples from a recorded motion, with no differentiated noise.

The identification model is eq. (1) in free motion, ``Y(q, q̇, q̇, q̈) π = τ``, and ``q̈`` is
never measured. Differentiating a noisy velocity amplifies its noise by ``1/dt``: at 1 kHz a
velocity noise of 1e-3 rad/s becomes an acceleration noise of 0.7 rad/s², a tenth of an
exciting motion's own acceleration, and least squares with noise in its regressor shrinks
the inertial parameters towards zero (errors in variables). As the identification
literature does it (Gautier & Khalil's IDIM-LS; Gautier, "Dynamic identification of robots
with power model", ICRA 1997; FIGAROH), the samples are conditioned first:

1. ``q``, ``q̇`` and ``τ`` through one zero-phase low-pass filter (a Butterworth filter of
   order :data:`FILTER_ORDER`, run forward and backward: no phase lag, so the filtered
   torque stays aligned with the filtered motion; the same filter on both sides of the
   model, "parallel filtering");
2. ``q̈`` by central differences of the *filtered* ``q̇``;
3. the filter's start and end transients dropped, then every ``stride``-th sample kept.

The cutoff comes from the motion's own spectrum (:func:`identification_cutoff`): a
multiple :data:`CUTOFF_FACTOR` of the band that holds all but 1e-4 of the energy of the
reference acceleration. Below it the filter passes the motion unchanged (its gain is
1 − 1e-9 at a fifth of the cutoff), above it the noise is cut: a white noise keeps a
fraction ``≈ 2 f_c dt`` of its variance (0.7 % at 3.3 Hz and 1 kHz).

What the model makes nonlinear in a fast way is filtered in parallel instead: the smooth
Coulomb sign ``tanh(q̇ / v_c)`` switches within ``v_c`` (0.01 rad/s) at each reversal, much
faster than the motion, so its column is computed from the unfiltered velocity and then
filtered like the torque (on the xArm7, computing it from the filtered velocity left a
0.14 N m residual and a 1 % force error; in parallel, the residual of the other arms).

The torque is the one held over each control period, so the torque that matches the
central difference at ``t_k`` is its mean over ``[t_{k−1}, t_{k+1}]``. A measurement that
arrives ``lag`` periods late (the state of ``t_k`` read at ``t_{k+lag}``) is paired back with
the torque of ``t_k``; :func:`~.identification.aligned_samples` finds the lag from the data.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike
from scipy.signal import butter, sosfiltfilt

from .._validation import FloatArray, positive_scalar
from ..errors import InvalidArgument

#: Order of the Butterworth low-pass (each pass; the zero-phase pair doubles its roll-off).
FILTER_ORDER = 4
#: The cutoff as a multiple of the motion's bandwidth: far enough above it that the filter
#: leaves the motion unchanged (gain 1 − 1e-9 at the bandwidth), as low as that allows to
#: cut the noise (docs/estimation.md compares 5, 10, 20 and 40).
CUTOFF_FACTOR = 5.0
#: The motion's bandwidth holds all but this fraction of its reference acceleration's energy.
BANDWIDTH_TAIL = 1e-4
#: The cutoff stays below this fraction of the sampling rate (a quarter of Nyquist: the
#: filter's design is then accurate).
MAX_CUTOFF_OF_RATE = 0.125
#: Filter time constants dropped at each end (its transient has decayed by then).
EDGE_PERIODS = 3.0
#: Samples kept per cutoff period (the data is band-limited: more would be redundant).
SAMPLES_PER_PERIOD = 8.0


@dataclass(frozen=True)
class IdentificationSamples:
    """Conditioned samples of a recorded motion, ready for a least-squares fit.

    Attributes:
        q: Filtered positions, shape (M, nq) [rad].
        dq: Filtered velocities, shape (M, nv) [rad/s].
        ddq: Accelerations from the filtered velocities, shape (M, nv) [rad/s²].
        tau: Filtered torques, shape (M, nv) [N m].
        t: Times of the samples, shape (M,) [s].
        cutoff: The filter's cutoff frequency [Hz].
        stride: Every how many recorded samples one is kept.
        independent_stride: The stride at which filtered residuals are uncorrelated
            (a cutoff's half period): a fit's covariance from these samples is scaled
            by ``independent_stride / stride``.
        lag: The measurement's delay they were aligned for [control periods].
        coulomb: The smooth Coulomb sign ``tanh(q̇ / v_c)`` of the unfiltered velocity,
            then filtered, shape (M, nv); ``None`` when not asked for.
    """

    q: FloatArray
    dq: FloatArray
    ddq: FloatArray
    tau: FloatArray
    t: FloatArray
    cutoff: float
    stride: int
    independent_stride: int
    lag: int = 0
    coulomb: FloatArray | None = None

    def __len__(self) -> int:
        return int(self.t.size)

    def select(self, rows: np.ndarray) -> IdentificationSamples:
        """The samples at ``rows`` (indices or a mask), same cutoff and strides."""
        return IdentificationSamples(
            self.q[rows],
            self.dq[rows],
            self.ddq[rows],
            self.tau[rows],
            self.t[rows],
            self.cutoff,
            self.stride,
            self.independent_stride,
            self.lag,
            None if self.coulomb is None else self.coulomb[rows],
        )


def motion_bandwidth(t: ArrayLike, ddq_reference: ArrayLike) -> float:
    """The frequency below which the reference acceleration holds all but
    :data:`BANDWIDTH_TAIL` of its energy [Hz] (its power spectrum, all joints together).

    Args:
        t: Sample times, shape (N,) [s], increasing, about evenly spaced.
        ddq_reference: The reference acceleration ``q̈_d``, shape (N, nv) [rad/s²].
    """
    times = np.asarray(t, dtype=float)
    accelerations = np.asarray(ddq_reference, dtype=float)
    if times.ndim != 1 or times.size < 8 or accelerations.shape[:1] != times.shape:
        raise InvalidArgument(
            "ddq_reference", "(N, nv) accelerations at N >= 8 times t", accelerations.shape
        )
    dt = (times[-1] - times[0]) / (times.size - 1)
    power = np.sum(np.abs(np.fft.rfft(accelerations, axis=0)) ** 2, axis=1)
    frequencies = np.fft.rfftfreq(times.size, dt)
    total = float(np.sum(power))
    if total == 0.0:
        raise InvalidArgument("ddq_reference", "a moving reference (some acceleration)", "zero")
    cumulative = np.cumsum(power) / total
    return float(frequencies[np.searchsorted(cumulative, 1.0 - BANDWIDTH_TAIL)])


def identification_cutoff(t: ArrayLike, ddq_reference: ArrayLike) -> float:
    """The filter's cutoff for a motion: :data:`CUTOFF_FACTOR` × :func:`motion_bandwidth`,
    at most :data:`MAX_CUTOFF_OF_RATE` of the sampling rate [Hz]."""
    times = np.asarray(t, dtype=float)
    bandwidth = motion_bandwidth(times, ddq_reference)
    rate = (times.size - 1) / (times[-1] - times[0])
    return min(CUTOFF_FACTOR * bandwidth, MAX_CUTOFF_OF_RATE * rate)


def identification_samples(
    t: ArrayLike,
    q: ArrayLike,
    dq: ArrayLike,
    tau: ArrayLike,
    cutoff: float,
    *,
    model: pin.Model | None = None,
    lag: int = 0,
    coulomb_velocity: float | FloatArray | None = None,
) -> IdentificationSamples:
    """Filter, differentiate and thin a recorded motion (module docstring).

    Args:
        t: Times of the control steps, shape (N,) [s], increasing.
        q: Measured positions, shape (N, nq) [rad].
        dq: Measured velocities, shape (N, nv) [rad/s].
        tau: The torque commanded at each step and held until the next, (N, nv) [N m].
        cutoff: The low-pass cutoff [Hz], > 0, below a quarter of the sampling rate.
        model: The robot's model, needed when ``nq != nv`` (continuous joints hold
            ``(cos, sin)`` pairs in ``q``, which neither interpolate nor filter): ``q`` is
            then filtered as its displacement from the first sample, unwrapped joint by
            joint (``pin.difference`` of successive samples, summed), and mapped back
            with ``pin.integrate``.
        lag: Pair the torque of step ``k`` with the measurement of step ``k + lag``
            (a measurement ``lag`` periods late), an integer >= 0.
        coulomb_velocity: ``v_c`` [rad/s] (a float or (nv,)) of a model with Coulomb
            friction: also give its smooth sign, filtered in parallel (module docstring).

    Raises:
        InvalidArgument: Shapes disagree, the cutoff is out of range, or the record is
            too short for the filter's transients.
    """
    times, Q, V, T = _record(t, q, dq, tau, lag)
    cutoff = positive_scalar("cutoff", cutoff)
    n = times.size
    # The state of t_k is the measurement of step k + lag.
    state_times, Q, V = times[: n - lag], Q[lag:], V[lag:]
    origin = Q[0].copy()
    if Q.shape[1] != V.shape[1]:
        if model is None or model.nq != Q.shape[1] or model.nv != V.shape[1]:
            raise InvalidArgument("model", f"the model of q (nq = {Q.shape[1]})", repr(model))
        Q = _unwrapped(model, Q)
    dt = (state_times[-1] - state_times[0]) / (state_times.size - 1)
    if cutoff >= 0.25 / dt:
        raise InvalidArgument("cutoff", f"a frequency in (0, {0.25 / dt:g}) Hz", cutoff)
    edge = math.ceil(EDGE_PERIODS / (cutoff * dt))
    stride = max(1, math.floor(1.0 / (SAMPLES_PER_PERIOD * cutoff * dt)))
    if state_times.size <= 2 * edge + 2:
        raise InvalidArgument(
            "t", f"more than {2 * edge + 2} samples at {cutoff:g} Hz", state_times.size
        )
    # A filter needs even samples: the record on a uniform grid of the mean period (a
    # jittery rate samples at uneven times; differentiating against them would multiply
    # the acceleration by the jitter).
    grid = state_times[0] + dt * np.arange(state_times.size)
    grid[-1] = min(grid[-1], state_times[-1])
    position = _interpolated(grid, state_times, Q)
    velocity = _interpolated(grid, state_times, V)
    torque = _held_means(grid, times, T)
    sections = butter(FILTER_ORDER, cutoff, fs=1.0 / dt, output="sos")
    coulomb = (
        None
        if coulomb_velocity is None
        else sosfiltfilt(sections, np.tanh(velocity / coulomb_velocity), axis=0)
    )
    velocity = sosfiltfilt(sections, velocity, axis=0)
    position = sosfiltfilt(sections, position, axis=0)
    torque = sosfiltfilt(sections, torque, axis=0)
    acceleration = np.gradient(velocity, dt, axis=0)
    keep = np.arange(edge, grid.size - edge, stride)
    if model is not None and model.nq != model.nv:
        position = np.array([pin.integrate(model, origin, v) for v in position[keep]])
    else:
        position = position[keep]
    return IdentificationSamples(
        q=position,
        dq=velocity[keep],
        ddq=acceleration[keep],
        tau=torque[keep],
        t=grid[keep],
        cutoff=cutoff,
        stride=stride,
        independent_stride=max(stride, math.floor(0.5 / (cutoff * dt))),
        lag=int(lag),
        coulomb=None if coulomb is None else coulomb[keep],
    )


def _record(
    t: ArrayLike, q: ArrayLike, dq: ArrayLike, tau: ArrayLike, lag: int
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The record's arrays ``(t, q, dq, tau)``, checked: N rows each, increasing times, a
    lag within the record."""
    times = np.asarray(t, dtype=float)
    Q, V, T = (np.asarray(x, dtype=float) for x in (q, dq, tau))
    n = times.size
    if times.ndim != 1 or Q.shape[:1] != (n,) or V.shape[:1] != (n,) or T.shape != V.shape:
        raise InvalidArgument(
            "q, dq, tau",
            f"arrays of N = {n} rows, dq and tau of one shape",
            f"{Q.shape}, {V.shape}, {T.shape}",
        )
    if isinstance(lag, bool) or not isinstance(lag, (int, np.integer)) or not 0 <= lag < n:
        raise InvalidArgument("lag", f"an integer in [0, {n})", repr(lag))
    if n < 3 or not np.all(np.diff(times) > 0.0):
        raise InvalidArgument("t", "increasing times, at least 3", times[:5].tolist())
    return times, Q, V, T


def _unwrapped(model: pin.Model, q: FloatArray) -> FloatArray:
    """Configurations (N, nq) as displacements (N, nv) from the first, summed step by step
    (``pin.difference`` of successive samples: a continuous joint's angle unwrapped)."""
    steps = [pin.difference(model, a, b) for a, b in itertools.pairwise(q)]
    return np.concatenate([np.zeros((1, model.nv)), np.cumsum(steps, axis=0)])


def _held_means(grid: FloatArray, times: FloatArray, torque: FloatArray) -> FloatArray:
    """The torque held from each ``times[k]`` to the next, as its exact mean over
    ``[u_{k−1}, u_{k+1}]`` of each grid point ``u_k`` (M, nv): differences of its
    integral, which is piecewise linear (one-sided at the ends)."""
    impulse = np.concatenate(
        [np.zeros((1, torque.shape[1])), np.cumsum(torque[:-1] * np.diff(times)[:, None], axis=0)]
    )
    ends = np.clip(np.concatenate([grid[:1], grid, grid[-1:]]), times[0], times[-1])
    integral = _interpolated(ends, times, impulse)
    return (integral[2:] - integral[:-2]) / (ends[2:] - ends[:-2])[:, None]


def _interpolated(at: FloatArray, times: FloatArray, values: FloatArray) -> FloatArray:
    """``values`` (N, m) sampled at ``times``, linearly interpolated at ``at`` (M, m)."""
    return np.column_stack([np.interp(at, times, column) for column in values.T])
