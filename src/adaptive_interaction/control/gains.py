"""Controller gains (Table 3), the matrix adaptation gain, and the blend between two gains."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import FloatArray, positive_diagonal, positive_scalar, vector
from ..dynamics.regressor import Regressor, excited_columns
from ..dynamics.wrench import wrench_indices
from ..errors import InvalidArgument
from ..robot import Robot

#: Rates of the gains derived from a robot (:meth:`Gains.for_robot`) [1/s]: damping
#: ``K_D / B_jj``, the sliding-surface slope ``Λ``, and the natural frequencies of the
#: parameter and wrench estimation loops (7)–(8), (15).
DAMPING_RATE = 20.0
SLOPE = 10.0
PARAMETER_RATE = 5.0
WRENCH_RATE = 15.0


def _check_gain(name: str, value: ArrayLike, allow_matrix: bool = False) -> None:
    if np.asarray(value).dtype.kind not in "iuf":  # "10" or True is not a gain
        raise InvalidArgument(name, "a positive real scalar or array", repr(value))
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as error:
        raise InvalidArgument(name, "a positive scalar or array", repr(value)) from error
    if not np.all(np.isfinite(array)):
        raise InvalidArgument(name, "finite values", array)
    if allow_matrix and array.ndim == 2:
        if array.shape[0] != array.shape[1] or not np.allclose(array, array.T, rtol=1e-12):
            raise InvalidArgument(name, "a symmetric square matrix", f"shape {array.shape}")
        try:
            np.linalg.cholesky(array)
        except np.linalg.LinAlgError as error:
            raise InvalidArgument(
                name, "a positive definite matrix", "a matrix that is not"
            ) from error
        return
    if array.ndim > 1 or array.size == 0:
        raise InvalidArgument(name, "a positive scalar or a 1-D array of positive values", array)
    if np.any(array <= 0):
        raise InvalidArgument(name, "strictly positive finite values", array)


@dataclass(frozen=True)
class Gains:
    """Controller gains, with the paper's meaning (Table 3). Scalars or diagonals.

    Attributes:
        k_d: ``K_D``, damping on ``σ`` [N m s/rad], shape () or (nv,).
        lam: ``Λ``, slope of the sliding variable ``σ = q̃̇ + Λ q̃`` [1/s], shape () or (nv,).
        k_pi: ``K_π``, the parameter block of ``K_πa`` in (8) (larger is slower adaptation):
            shape (), (n_params,) or a symmetric positive definite (n_params, n_params)
            matrix (see :func:`adaptation_gain`).
        k_h: ``K_h``, the wrench block of ``K_πa`` in (8) and the gain of (15), shape () or
            (r,); ``ĥ̇ = K_h⁻¹ S J σ``, so ``K_h`` is in [m/N]. Table 3: ``5e-4``.
    """

    k_d: ArrayLike = 10.0
    lam: ArrayLike = 10.0
    k_pi: ArrayLike = 1.0
    k_h: ArrayLike = 5e-4

    def __post_init__(self) -> None:
        for name in ("k_d", "lam", "k_pi", "k_h"):
            _check_gain(f"gains.{name}", getattr(self, name), allow_matrix=name == "k_pi")

    @classmethod
    def paper(cls) -> Gains:
        """Table 3 of the paper: ``K_D = 10``, ``Λ = 10``, ``K_π = 1``, ``K_h = 5e-4``, tuned
        for its 2-DOF arm (on a light arm, ``K_D dt / B`` exceeds 2 and the loop diverges)."""
        return cls(k_d=10.0, lam=10.0, k_pi=1.0, k_h=5e-4)

    @classmethod
    def for_robot(
        cls,
        robot: Robot,
        q: FloatArray | None = None,
        control_rate: float = 1000.0,
        wrench: tuple[str, ...] | None = None,
    ) -> Gains:
        """Gains scaled to a robot's inertia at ``q`` (default its reference posture).

        The rule keeps every loop's rate the same on any arm, heavy or light:

        * ``K_D = DAMPING_RATE · diag(B(q))`` [N m s/rad]: ``σ`` decays at 20 /s on every
          joint, and ``K_D dt / B_jj = 0.02`` at 1 kHz (the discrete loop needs < 2; the
          paper's ``K_D = 10`` on a 1e-3 kg m² wrist is 10);
        * ``Λ = SLOPE`` = 10 /s;
        * ``K_π = σ_max(Y)² / (PARAMETER_RATE² · min_j B_jj)`` (scalar), ``Y`` at ``q`` with
          ``q̇_r = 1`` rad/s and ``q̈_r = 1`` rad/s² per joint: the ``σ``–``π̃`` loop of (7)–(8)
          then oscillates at most at 5 /s, below the damping;
        * ``K_h = diag(S J B⁻¹ Jᵀ Sᵀ) / WRENCH_RATE²`` [m/N], per component: the ``σ``–``h̃``
          loop of (15) runs at about 15 /s in *every* estimated direction (the paper's 5e-4
          gives about 10 /s on its arm). One scalar from the largest eigenvalue made the
          weakly coupled directions 5–20× slower: on the asr TwoDofs the estimate of the
          normal force lagged by a second and the force loop (19) oscillated (28 % error);
          per component it holds to 0.7 %.

        Args:
            robot: The robot.
            q: Configuration (nq,) where the inertia is taken; default the reference posture.
            control_rate: Control frequency [Hz], > 0: the rates must stay well below it.
            wrench: Estimated components; default the robot's.

        Raises:
            InvalidArgument: ``control_rate`` too low for the rates (below 10 × 20 /s).
        """
        control_rate = positive_scalar("control_rate", control_rate)
        if DAMPING_RATE / control_rate > 0.1:
            raise InvalidArgument(
                "control_rate", f"at least {10 * DAMPING_RATE:g} Hz for these rates", control_rate
            )
        model, data = robot.model, robot.model.createData()
        q = robot.reference_posture if q is None else vector("q", q, robot.nq)
        B = pin.crba(model, data, q)
        B = np.triu(B) + np.triu(B, 1).T
        # A joint that moves no mass (B_jj = 0) would get no damping: floor it at 1e-6 of
        # the largest diagonal entry, so the gains stay valid (the arm is then singular).
        inertia = np.maximum(np.diag(B), 1e-6 * float(np.max(np.diag(B))))
        regressor = Regressor(robot)
        ones = np.ones(robot.nv)
        Y = regressor(q, np.zeros(robot.nv), ones, ones)
        k_pi = float(np.linalg.norm(Y, 2)) ** 2 / (PARAMETER_RATE**2 * float(inertia.min()))
        J = pin.computeFrameJacobian(model, data, q, robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED)
        SJ = J[list(wrench_indices(robot.wrench if wrench is None else wrench))]
        mobility = np.diag(SJ @ np.linalg.solve(B, SJ.T)).copy()
        if not float(mobility.max()) > 0.0:  # components the arm cannot feel here (eq. 18)
            mobility[:] = float(np.max(np.diag(J @ np.linalg.solve(B, J.T))))
        # A component the arm barely feels gets the floor, not an infinite rate.
        k_h = np.maximum(mobility, 1e-6 * float(mobility.max())) / WRENCH_RATE**2
        return cls(k_d=DAMPING_RATE * inertia, lam=SLOPE, k_pi=k_pi, k_h=k_h)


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
        alpha = min(1.0, self.elapsed / self.duration)
        (k_d0, lam0), (k_d1, lam1) = self.start, self.end
        k_d = (1.0 - alpha) * k_d0 + alpha * k_d1
        lam = (1.0 - alpha) * lam0 + alpha * lam1
        return k_d, lam, alpha >= 1.0


class GainSchedule:
    """The gains in force: the :class:`Gains` and the ``K_D``, ``Λ`` diagonals (nv,) that
    the torque uses, which a change can blend over time (:class:`GainBlend`).

    Args:
        gains: The initial gains.
        nv: Number of joints.
    """

    def __init__(self, gains: Gains, nv: int) -> None:
        self.nv = nv
        self.initial = gains
        self.blend: GainBlend | None = None
        self.k_d: FloatArray = np.zeros(nv)
        self.lam: FloatArray = np.zeros(nv)
        self.set(gains)

    def set(self, gains: Gains, blend_time: float = 0.0) -> None:
        """Make ``gains`` current; ``K_D``, ``Λ`` move to them over ``blend_time`` [s]."""
        blend_time = positive_scalar("blend_time", blend_time, allow_zero=True)
        k_d = positive_diagonal("gains.k_d", gains.k_d, self.nv)
        lam = positive_diagonal("gains.lam", gains.lam, self.nv)
        self.gains = gains
        if blend_time > 0.0:
            self.blend = GainBlend((self.k_d.copy(), self.lam.copy()), (k_d, lam), blend_time)
        else:
            self.blend = None
            self.k_d, self.lam = k_d, lam

    def advance(self, dt: float) -> None:
        """Advance a running blend by ``dt`` [s]."""
        assert self.blend is not None
        self.k_d, self.lam, finished = self.blend.advance(dt)
        if finished:
            self.blend = None

    @property
    def changed(self) -> bool:
        """Whether the gains differ from the initial ones or are still blending."""
        return self.gains is not self.initial or self.blend is not None


def adaptation_gain(
    information: FloatArray, rate: float, regularization: float = 1e-4
) -> FloatArray:
    """A matrix ``K_π`` for law (8) under which every excited direction adapts at ``rate``.

    With the information matrix ``M = mean(Yᵀ Y)`` of a planned trajectory (eq. 12,
    :meth:`Regressor.information_matrix`), ``K_π = M / rate`` makes the averaged error
    dynamics ``π̃̇ ≈ −K_π⁻¹ M π̃ / K_D`` isotropic: every excited direction converges at
    ``rate / K_D`` instead of at a speed set by its own, possibly tiny, eigenvalue. The
    matrix is computed in column-normalised coordinates and regularised by
    ``regularization`` (relative to the largest normalised eigenvalue), so directions that
    the trajectory does not excite adapt slowly instead of not at all. Any symmetric
    positive definite ``K_π`` keeps the Lyapunov argument (9)–(10).

    Args:
        information: ``M``, shape (p, p), symmetric positive semi-definite.
        rate: Adaptation speed [same units as ``K_D``], > 0.
        regularization: Relative floor on the normalised eigenvalues, > 0.

    Returns:
        ``K_π``, shape (p, p), symmetric positive definite.
    """
    M = np.asarray(information, dtype=float)
    if M.ndim != 2 or M.shape[0] != M.shape[1] or not np.all(np.isfinite(M)):
        raise InvalidArgument("information", "a finite square matrix", f"shape {M.shape}")
    rate = positive_scalar("rate", rate)
    regularization = positive_scalar("regularization", regularization)
    if not np.allclose(M, M.T, rtol=1e-9, atol=1e-12 * float(np.max(np.abs(M)) or 1.0)):
        raise InvalidArgument("information", "a symmetric matrix", "an asymmetric one")
    diagonal = np.diag(M).copy()
    if np.any(diagonal < 0):
        raise InvalidArgument("information", "a positive semi-definite matrix", "negative diagonal")
    scale, _ = excited_columns(M)
    normalised = M / np.outer(scale, scale)
    normalised = 0.5 * (normalised + normalised.T)
    largest = float(np.linalg.eigvalsh(normalised)[-1])
    normalised += regularization * max(largest, 1.0) * np.eye(M.shape[0])
    return np.outer(scale, scale) * normalised / rate
