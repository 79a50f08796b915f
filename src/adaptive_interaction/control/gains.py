"""Controller gains (Table 3), sized to any arm, and the matrix adaptation gain."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import FloatArray, check_type, positive_scalar, vector
from ..dynamics.information import excited_columns
from ..dynamics.regressor import Regressor
from ..dynamics.wrench import wrench_indices
from ..errors import InvalidArgument, ModelError, UnresolvedContact
from ..robot import Robot

#: The largest ``Λ dt`` a control period may have: the errors' mixing is a first-order
#: discretisation of ``σ = q̃̇ + Λ q̃``; at ``Λ dt = 1`` one period spans the whole error
#: decay (``dt = 1 s`` with the paper's gains moved ``π̂`` by 2.2 in one step).
MAX_SLOPE_STEP = 0.5
#: The ``(λ_max(B⁻¹ K_D) + max Λ) dt`` beyond which the loop of (7) diverges: with a
#: matched model and the torque held over the period, each joint's error obeys
#: ``ë = −(λ + Λ) ė − λ Λ e`` sampled at ``dt``, whose characteristic polynomial has a
#: root at ``z = −1`` when ``(λ + Λ) dt = 2`` (measured on the paper arm at
#: ``Λ dt = 0.5``: ``λ dt = 1.4`` stable, 1.55 diverging). (:meth:`Gains.for_robot`
#: designs for ``λ dt`` at most :data:`MAX_DAMPING_STEP`.)
DIVERGING_DAMPING_STEP = 2.0
#: The largest ``ω_c dt`` at which a loop resolves a contact of natural frequency
#: ``ω_c = √(k / m_n)`` (:mod:`adaptive_interaction.scenarios.contact_rate`).
CONTACT_RESOLUTION = 1.0

#: Rates of the gains derived from a robot (:meth:`Gains.for_robot`) [1/s]: damping
#: ``K_D / B_jj``, the sliding-surface slope ``Λ``, and the natural frequencies of the
#: parameter and wrench estimation loops (7)–(8), (15).
DAMPING_RATE = 20.0
SLOPE = 10.0
PARAMETER_RATE = 5.0
WRENCH_RATE = 15.0
#: With a contact stiffness given (:meth:`Gains.for_robot`): the rate [1/s] at which the
#: estimate builds the force against that surface, and the damping ratio kept on the
#: (then faster) ``σ``–``h̃`` loop; ``K_D dt / B_jj`` stays at most ``MAX_DAMPING_STEP``.
FORCE_BUILD_RATE = 2.0
ESTIMATE_DAMPING_RATIO = 0.7
MAX_DAMPING_STEP = 0.5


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


_FIELDS = ("k_d", "lam", "k_pi", "k_h")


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
        for name in _FIELDS:
            value = getattr(self, name)
            _check_gain(f"gains.{name}", value, allow_matrix=name == "k_pi")
            if isinstance(value, np.ndarray) or np.ndim(value) > 0:  # the caller's may change
                array = np.array(value, dtype=float)
                array.flags.writeable = False
                object.__setattr__(self, name, float(array) if array.ndim == 0 else array)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Gains):
            return NotImplemented
        return all(np.array_equal(getattr(self, n), getattr(other, n)) for n in _FIELDS)

    def __hash__(self) -> int:
        return hash(tuple(np.asarray(getattr(self, n), dtype=float).tobytes() for n in _FIELDS))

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
        contact_stiffness: float | None = None,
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
        * ``K_h = λ_max(S J B⁻¹ Jᵀ Sᵀ) / WRENCH_RATE²`` [m/N]: the ``σ``–``h̃`` loop of (15)
          at most at 15 /s (the paper's 5e-4 gives about 10 /s on its arm). One scalar, from
          the largest eigenvalue, on purpose: a per-component ``K_h`` from the diagonal at
          ``q`` gave a component the arm barely feels at ``q`` (the paper arm's x at its
          stretched reference pose: 0) a near-zero ``K_h``, which diverged as soon as
          free motion made that component felt.

        With ``contact_stiffness`` ``k`` [N/m] (the surface a contact task presses on), the
        force components also get ``K_h ≤ Λ / (k · FORCE_BUILD_RATE)``. Pressed on a
        surface much stiffer than the arm's position loop (``K_D Λ`` in the Cartesian
        space: 2–150 N/m on 0.01–0.5 kg arms against 5000 N/m), the tip stops and the
        force builds through the estimate alone: the position error ``e`` drives
        ``ĥ̇ = e Λ / K_h``, so the force settles at ``Λ / (k K_h)`` [1/s] — 0.015 /s on the
        finger_edu with the rule above, and the loop (19) wound up. The bound sets it to
        2 /s whatever the arm (on the 1e-3 of the table tasks at ``k`` = 5000 N/m). The
        ``σ``–``h̃`` loop then runs at ``ω = √((S J B⁻¹ Jᵀ Sᵀ)_ii / K_h)``; ``K_D``'s rate
        is raised to ``2 · 0.7 · ω`` to keep it damped, at most ``MAX_DAMPING_STEP`` per
        control period (the discrete loop needs ``K_D dt / B_jj < 2``).

        Args:
            robot: The robot.
            q: Configuration (nq,) where the inertia is taken; default the reference posture.
            control_rate: Control frequency [Hz], > 0: the rates must stay well below it.
            wrench: Estimated components; default the robot's.
            contact_stiffness: Stiffness [N/m] of the surface a contact task presses on
                (see above); ``None``: no contact term.

        All damping rates are capped so that ``dt λ_max(B⁻¹ K_D) <= MAX_DAMPING_STEP``
        with the joints' coupling (a per-joint cap missed a Panda with joints 5 and 7
        locked: 2.8, unstable).

        Raises:
            InvalidArgument: ``control_rate`` too low for the rates (below 10 × 20 /s).
            ModelError: A joint moves no mass (:func:`mass_matrix`).
        """
        control_rate = positive_scalar("control_rate", control_rate)
        if DAMPING_RATE / control_rate > 0.1:
            raise InvalidArgument(
                "control_rate", f"at least {10 * DAMPING_RATE:g} Hz for these rates", control_rate
            )
        check_type("robot", robot, Robot)
        model, data = robot.model, robot.model.createData()
        q = robot.reference_posture if q is None else vector("q", q, robot.nq)
        B = mass_matrix(robot, q)
        inertia = np.diag(B).copy()
        # K_D = rate · diag(B): the coupled discrete loop needs dt λ_max(B⁻¹ K_D) < 2, which
        # is rate · dt · c with c = λ_max(D^½ B⁻¹ D^½) >= 1 (= 1 for a diagonal B; 5.6 on a
        # Panda with joints 5 and 7 locked, whose joints 1 and 3 nearly align).
        max_rate = MAX_DAMPING_STEP * control_rate / joint_coupling(B)
        regressor = Regressor(robot)
        ones = np.ones(robot.nv)
        Y = regressor(q, np.zeros(robot.nv), ones, ones)
        k_pi = float(np.linalg.norm(Y, 2)) ** 2 / (PARAMETER_RATE**2 * float(inertia.min()))
        J = pin.computeFrameJacobian(model, data, q, robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED)
        components = robot.wrench if wrench is None else wrench
        SJ = J[list(wrench_indices(components))]
        M_h = SJ @ np.linalg.solve(B, SJ.T)
        largest = float(np.linalg.eigvalsh(M_h)[-1])
        if not largest > 0.0:  # components the arm cannot feel here (eq. 18): any rows'
            largest = float(np.linalg.eigvalsh(J @ np.linalg.solve(B, J.T))[-1])
        k_h: FloatArray | float = largest / WRENCH_RATE**2
        damping_rate = min(DAMPING_RATE, max_rate)
        if contact_stiffness is not None:
            stiffness = positive_scalar("contact_stiffness", contact_stiffness)
            _warn_unresolved(robot, M_h, components, stiffness, control_rate)
            mobility = np.maximum(np.diag(M_h), 1e-6 * largest)
            k_h, damping_rate = _contact_gains(
                mobility, largest / WRENCH_RATE**2, components, stiffness, max_rate
            )
        return cls(k_d=damping_rate * inertia, lam=SLOPE, k_pi=k_pi, k_h=k_h)


def adaptation_gain(
    information: FloatArray, rate: float, regularization: float = 1e-4
) -> FloatArray:
    """A matrix ``K_π`` for law (8) under which every excited direction adapts at ``rate``.

    With the information matrix ``M = mean(Yᵀ Y)`` of a planned trajectory (eq. 12,
    :func:`~adaptive_interaction.dynamics.information.information_matrix`),
    ``K_π = M / rate`` makes the averaged error dynamics ``π̃̇ ≈ −K_π⁻¹ M π̃ / K_D``
    isotropic: every excited direction converges at ``rate / K_D`` instead of at a speed
    set by its own, possibly tiny, eigenvalue. The matrix is computed in column-normalised
    coordinates and regularised by ``regularization`` (relative to the largest normalised
    eigenvalue), so directions that the trajectory does not excite adapt slowly instead of
    not at all. Any symmetric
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


def _contact_gains(
    mobility: FloatArray,
    k_h: float,
    components: tuple[str, ...],
    stiffness: float,
    max_rate: float,
) -> tuple[FloatArray, float]:
    """``K_h`` bounded for a contact of ``stiffness`` [N/m] on the force components, and the
    damping rate [1/s] that keeps the faster ``σ``–``h̃`` loop damped, at most ``max_rate``
    (:meth:`Gains.for_robot`)."""
    forces = np.array([name in ("fx", "fy", "fz") for name in components])
    bound = SLOPE / (stiffness * FORCE_BUILD_RATE)
    # The fastest the σ–h̃ loop may run with K_D's rate capped (ω ≤ max_rate / (2 ζ)).
    fastest = max_rate / (2.0 * ESTIMATE_DAMPING_RATIO)
    gains = np.where(forces, np.minimum(k_h, np.maximum(bound, mobility / fastest**2)), k_h)
    omega = float(np.sqrt(np.max(mobility / gains)))
    return gains, min(max(DAMPING_RATE, 2.0 * ESTIMATE_DAMPING_RATIO * omega), max_rate)


def _warn_unresolved(
    robot: Robot, mobility: FloatArray, components: tuple[str, ...], stiffness: float, rate: float
) -> None:
    """Warn (:class:`UnresolvedContact`) if the contact's fastest natural frequency along
    the estimated forces, ``ω_c = √(k λ_max(S J B⁻¹ Jᵀ Sᵀ))``, exceeds
    ``CONTACT_RESOLUTION · rate``: a loop at ``rate`` [Hz] then samples the contact too
    coarsely to hold a force on it."""
    forces = [i for i, name in enumerate(components) if name.startswith("f")]
    if not forces:
        return
    block = mobility[np.ix_(forces, forces)]
    omega = math.sqrt(stiffness * max(float(np.linalg.eigvalsh(block)[-1]), 0.0))
    if omega > CONTACT_RESOLUTION * rate:
        warnings.warn(
            f"contact_stiffness = {stiffness:g} N/m is too stiff for {robot.name} at "
            f"{rate:g} Hz: the tip's contact rings at ω_c = {omega:.3g} rad/s, ω_c dt = "
            f"{omega / rate:.3g} > {CONTACT_RESOLUTION:g}, and a loop that slow cannot hold "
            f"a force on it (a control_rate of {omega / CONTACT_RESOLUTION:.3g} Hz or more, "
            "or a softer surface)",
            UnresolvedContact,
            stacklevel=3,
        )


def damping_rate(robot: Robot, q: FloatArray, k_d: FloatArray) -> float:
    """``λ_max(B(q)⁻¹ K_D)`` [1/s]: the fastest rate at which the damping ``K_D`` (nv,)
    [N m s/rad] drives ``σ`` at ``q`` (nq,) (:func:`mass_matrix`)."""
    scale = np.sqrt(k_d)
    inverse = np.linalg.inv(mass_matrix(robot, q))
    return float(np.linalg.eigvalsh(scale[:, None] * inverse * scale)[-1])


def valid_configuration(model: pin.Model, q: FloatArray) -> bool:
    """Whether ``q`` is finite with unit (cos, sin) pairs on continuous joints."""
    return math.isfinite(float(q @ q)) and (
        model.nq == model.nv or pin.isNormalized(model, q, 1e-6)
    )


def mass_matrix(robot: Robot, q: FloatArray) -> FloatArray:
    """``B(q)`` (nv, nv), symmetric [kg m², kg m, kg].

    Raises:
        ModelError: ``B`` is singular: a joint moves no mass (a last link without an
            ``<inertial>`` and no armature); it names the joint.
    """
    B = pin.crba(robot.model, robot.model.createData(), q)
    B = np.triu(B) + np.triu(B, 1).T
    eigenvalues, vectors = np.linalg.eigh(B)
    if not eigenvalues[0] > 1e-12 * max(float(eigenvalues[-1]), 1e-300):
        joint = robot.joint_names[int(np.argmax(np.abs(vectors[:, 0])))]
        raise ModelError(
            f"robot: joint {joint!r} of {robot.name} moves no mass (its mass matrix is "
            "singular): give the link it carries an <inertial>, or the joint an armature"
        )
    return np.asarray(B)


def joint_coupling(B: FloatArray) -> float:
    """``c = λ_max(D^½ B⁻¹ D^½)`` with ``D = diag(B)``: 1 for decoupled joints, and what a
    per-joint damping rate is multiplied by in the coupled loop (``λ_max(B⁻¹ K_D) = rate
    · c`` for ``K_D = rate · D``)."""
    scale = np.sqrt(np.diag(B))
    return float(np.linalg.eigvalsh(scale[:, None] * np.linalg.inv(B) * scale)[-1])


def checked_period(dt: float, slope: float) -> float:
    """``dt`` > 0 [s] and short against the sliding surface (``slope = max Λ`` [1/s]):
    ``Λ dt <= MAX_SLOPE_STEP``."""
    if not (isinstance(dt, float) and 0.0 < dt < math.inf):
        dt = positive_scalar("dt", dt)
    if slope * dt > MAX_SLOPE_STEP:
        raise InvalidArgument(
            "dt",
            f"a control period with Λ dt <= {MAX_SLOPE_STEP:g} (here <= "
            f"{MAX_SLOPE_STEP / slope:g} s at Λ = {slope:g} /s)",
            dt,
        )
    return dt
