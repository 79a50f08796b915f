"""The mixing map: every vector a control step builds from the errors, in one product.

With ``q̃ = q_d − q`` and ``q̃̇ = q̇_d − q̇``, the step needs (eq. 7 and its estimation laws)
``σ = q̃̇ + Λ q̃``, ``q̇_r = q̇_d + Λ q̃``, ``q̈_r = q̈_d + Λ q̃̇``, the regressor's
polarisation velocities ``(q̇ ± q̇_r)/2``, ``K_D σ``, ``K_D σ + F̂ q̇_r`` (the RNEA path's
damping and viscous friction) and ``dt σ``, ``dt K_h⁻¹ σ`` (the laws' increments). All are
linear in the stacked inputs ``z = [q_d, q̇_d, q, q̇, q̈_d]``, so one matrix–vector product
``w = M z`` gives them all: a dozen NumPy calls per step instead of fifty.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from .._validation import FloatArray
from ..errors import InvalidArgument, NonFiniteValue

#: The step's inputs, in the order of :meth:`ErrorMixing.apply`'s arguments.
INPUTS = ("q", "dq", "q_d", "dq_d", "ddq_d")
#: The magnitude from which an input is refused (1e154: its square overflows float64).
HUGE = 1e154

#: Blocks of the output ``w``, in order. The first must stay first: the controller lays
#: ``w`` out right after ``Y_aᵀ``'s rows so that ``K_D σ`` is ``Y_aᵀ``'s last row.
BLOCKS = (
    "damping_free",
    "sigma",
    "dq_r",
    "ddq_r",
    "half_sum",
    "half_difference",
    "damping_id",
    "sigma_dt",
    "sigma_wrench",
)

_SIGMA, _SIGMA_DT, _SIGMA_WRENCH = (BLOCKS.index(b) for b in ("sigma", "sigma_dt", "sigma_wrench"))

_VECTOR_JOINTS = {
    "JointModelRX",
    "JointModelRY",
    "JointModelRZ",
    "JointModelRevoluteUnaligned",
    "JointModelPX",
    "JointModelPY",
    "JointModelPZ",
    "JointModelPrismaticUnaligned",
}


class ErrorMixing:
    """The linear map from ``z = [q_d, q̇_d, q, q̇, q̈_d]`` to the step's vectors.

    On arms whose configuration is not a plain vector (continuous joints: ``nq ≠ nv``),
    ``z = [q̃, q̇_d, 0, q̇, q̈_d]`` with ``q̃ = pin.difference(q, q_d)``.

    Args:
        model: The controller's Pinocchio model.
        out: The output buffer ``w``, shape (len(BLOCKS) · nv,); each block is exposed as
            an attribute named in :data:`BLOCKS` (a view, shape (nv,)).
    """

    def __init__(self, model: pin.Model, out: FloatArray) -> None:
        nv = model.nv
        self.model, self.nv, self.out = model, nv, out
        self.vector_error = model.nq == nv and all(
            model.joints[j].shortname() in _VECTOR_JOINTS for j in range(1, model.njoints)
        )
        (
            self.damping_free,
            self.sigma,
            self.dq_r,
            self.ddq_r,
            self.half_sum,
            self.half_difference,
            self.damping_id,
            self.sigma_dt,
            self.sigma_wrench,
        ) = (out[i * nv : (i + 1) * nv] for i in range(len(BLOCKS)))
        self._z = np.zeros(5 * nv)
        self.matrix = np.zeros((len(BLOCKS) * nv, 5 * nv))
        # The σ block and its two dt-scaled copies, as views (a slice costs ~0.2 µs).
        self._period_blocks = tuple(
            self.matrix[i * nv : (i + 1) * nv] for i in (_SIGMA, _SIGMA_DT, _SIGMA_WRENCH)
        )

    def rebuild(
        self,
        k_d: FloatArray,
        lam: FloatArray,
        friction: FloatArray,
        dt: float,
        wrench_scale: float,
    ) -> None:
        """Build the map for gains ``K_D``, ``Λ`` (nv,), viscous friction ``F̂`` (nv,),
        period ``dt`` [s] and wrench-law scale ``dt K_h⁻¹`` (uniform ``K_h``) or ``dt``."""
        nv = self.nv
        eye, zero = np.eye(nv), np.zeros((nv, nv))
        lam, k_d = np.diag(lam), np.diag(k_d)
        # In terms of x = [q̃, q̃̇, q̇, q̇_d, q̈_d]:
        sigma = np.hstack([lam, eye, zero, zero, zero])  # q̃̇ + Λ q̃
        dq_r = np.hstack([lam, zero, zero, eye, zero])  # q̇_d + Λ q̃
        ddq_r = np.hstack([zero, lam, zero, zero, eye])  # q̈_d + Λ q̃̇
        dq = np.hstack([zero, zero, eye, zero, zero])
        blocks = {
            "damping_free": k_d @ sigma,
            "sigma": sigma,
            "dq_r": dq_r,
            "ddq_r": ddq_r,
            "half_sum": 0.5 * (dq + dq_r),
            "half_difference": 0.5 * (dq - dq_r),
            "damping_id": k_d @ sigma + np.diag(friction) @ dq_r,
            "sigma_dt": dt * sigma,
            "sigma_wrench": wrench_scale * sigma,
        }
        # x = T z
        T = np.block(
            [
                [eye, zero, -eye, zero, zero],
                [zero, eye, zero, -eye, zero],
                [zero, zero, zero, eye, zero],
                [zero, eye, zero, zero, zero],
                [zero, zero, zero, zero, eye],
            ]
        )
        for index, name in enumerate(BLOCKS):
            self.matrix[index * nv : (index + 1) * nv] = blocks[name] @ T

    def set_period(self, dt: float, wrench_scale: float) -> None:
        """Rescale the two ``dt``-dependent blocks in place (no allocation: a loop that
        passes a measured, jittery ``dt`` stays fast)."""
        sigma, sigma_dt, sigma_wrench = self._period_blocks
        np.multiply(sigma, dt, out=sigma_dt)
        np.multiply(sigma, wrench_scale, out=sigma_wrench)

    def apply(
        self,
        q: FloatArray,
        dq: FloatArray,
        q_d: FloatArray,
        dq_d: FloatArray,
        ddq_d: FloatArray,
    ) -> None:
        """``w = M z`` for the measured ``(q, q̇)`` and the reference ``(q_d, q̇_d, q̈_d)``.

        Raises:
            NonFiniteValue: An input holds NaN or inf (named before any NumPy warning can
                come), or an entry of magnitude :data:`HUGE` or more (its square
                overflows: NumPy warns once first, or, with warnings raised as errors,
                the controller turns that warning into this same error).
        """
        z = self._z
        if self.vector_error:
            np.concatenate((q_d, dq_d, q, dq, ddq_d), out=z)
        else:
            nv = self.nv
            for name, value in (("q", q), ("q_d", q_d)):
                if not pin.isNormalized(self.model, value, 1e-6):  # cos² + sin² = 1
                    check_finite((q, dq, q_d, dq_d, ddq_d))  # (a NaN is named as one)
                    raise InvalidArgument(
                        name,
                        "unit (cos, sin) pairs on continuous joints (pinocchio.normalize)",
                        value,
                    )
            z[:nv] = pin.difference(self.model, q, q_d)
            z[nv : 2 * nv] = dq_d
            z[3 * nv : 4 * nv] = dq
            z[4 * nv :] = ddq_d
        if not math.isfinite(z.dot(z)):  # NaN/inf warn not; |z_i| >= HUGE warns "overflow"
            check_finite((q, dq, q_d, dq_d, ddq_d))
        self.matrix.dot(z, out=self.out)


def check_finite(arrays: tuple[FloatArray, ...]) -> None:
    """Raise :class:`NonFiniteValue` naming the first input (of :data:`INPUTS`) with NaN/inf,
    else the first with an entry of magnitude :data:`HUGE` or more."""
    for name, array in zip(INPUTS, arrays, strict=True):
        if not np.all(np.isfinite(array)):
            raise NonFiniteValue(name, "finite values", f"{array}")
    for name, array in zip(INPUTS, arrays, strict=True):
        if np.any(np.abs(array) >= HUGE):
            raise NonFiniteValue(
                name, f"magnitudes below {HUGE:g} (their squares overflow)", f"{array}"
            )
