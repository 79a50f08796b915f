"""Physical consistency of the parameter vector: pseudo-inertias, margins, violations.

A body's ten dynamic parameters ``π_b = [m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]``
(:meth:`pinocchio.Inertia.toDynamicParameters`: mass [kg], first moment ``h = m c``
[kg m], rotational inertia ``Ī`` about the joint-frame origin [kg m²]) are those of some
mass distribution if and only if its *pseudo-inertia* (Wensing, Kim & Slotine, "Linear
matrix inequalities for physically consistent inertial parameter identification: a
statistical perspective on the mass distribution", IEEE RA-L 3(1):60–67, 2018; arXiv
2017)::

    J(π_b) = ∫ [x; 1] [x; 1]ᵀ dm = [[Σ, h], [hᵀ, m]],    Σ = ½ tr(Ī) 1₃ − Ī,

is positive semi-definite. This module asks for the strict ``J ≻ 0`` (which excludes
only degenerate bodies: point masses, rods, plates), the set the log-Cholesky map
(:mod:`~adaptive_interaction.dynamics.log_cholesky`) covers. By the Schur complement
``J ≻ 0`` is ``m > 0`` together with ``Σ − h hᵀ / m ≻ 0``, i.e. the principal moments
``I₁, I₂, I₃`` of the inertia about the centre of mass satisfy the triangle inequalities
strictly (``I_i + I_j > I_k``).

The friction and armature entries of ``π`` (names ending in ``.fv``, ``.Ia``, ``.fc``) must
be ``>= 0`` (:func:`nonnegative_indices`).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import FloatArray, _describe, positive_scalar, vector
from ..errors import InvalidArgument
from .regressor import Regressor

__all__ = [
    "NONNEGATIVE_SUFFIXES",
    "NonPhysicalParameters",
    "is_physical",
    "nonnegative_indices",
    "physical_margin",
    "physical_violations",
    "pseudo_inertia",
]

#: Suffixes of the parameter names that must be >= 0 (viscous friction, armature, Coulomb).
NONNEGATIVE_SUFFIXES: tuple[str, ...] = ("fv", "Ia", "fc")


class NonPhysicalParameters(InvalidArgument):
    """A parameter vector is not physically consistent.

    Attributes:
        violations: One message per offending body or entry (see :func:`physical_violations`).
    """

    def __init__(self, argument: str, violations: list[str]) -> None:
        self.violations = tuple(violations)
        super().__init__(
            argument,
            "physically consistent parameters (positive-definite pseudo-inertia per body, "
            "friction and armature >= 0)",
            "; ".join(violations),
        )


# ---------------------------------------------------------------------------- validity
def _pseudo_inertias(blocks: FloatArray) -> FloatArray:
    """Pseudo-inertias of a stack of dynamic-parameter blocks, (n, 10) -> (n, 4, 4)."""
    m, h = blocks[:, 0], blocks[:, 1:4]
    ixx, ixy, iyy, ixz, iyz, izz = (blocks[:, k] for k in range(4, 10))
    half_trace = 0.5 * (ixx + iyy + izz)
    J = np.empty((blocks.shape[0], 4, 4))
    J[:, 0, 0] = half_trace - ixx
    J[:, 1, 1] = half_trace - iyy
    J[:, 2, 2] = half_trace - izz
    J[:, 0, 1] = J[:, 1, 0] = -ixy
    J[:, 0, 2] = J[:, 2, 0] = -ixz
    J[:, 1, 2] = J[:, 2, 1] = -iyz
    J[:, :3, 3] = h
    J[:, 3, :3] = h
    J[:, 3, 3] = m
    return J


def pseudo_inertia(block: ArrayLike) -> FloatArray:
    """Pseudo-inertia ``J = [[½ tr(Ī) 1₃ − Ī, h], [hᵀ, m]]`` of one body (Wensing et al. 2017).

    Args:
        block: Dynamic parameters ``[m, hx, hy, hz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]``, shape
            (10,): mass [kg], first moment ``h = m c`` [kg m], inertia about the frame
            origin [kg m²].

    Returns:
        ``J``, shape (4, 4), symmetric; the upper-left block is ``∫ x xᵀ dm`` [kg m²], the
        last column ``[h; m]``. Equals ``pin.PseudoInertia.FromDynamicParameters(block)
        .toMatrix()``.
    """
    return _pseudo_inertias(vector("block", block, 10)[None, :])[0]


def is_physical(block: ArrayLike, tolerance: float = 0.0) -> bool:
    """Whether one body's parameters are physically consistent: ``λ_min(J) > tolerance``.

    ``J ≻ 0`` ⇔ ``m > 0`` and the principal moments about the centre of mass satisfy the
    triangle inequalities strictly (Wensing et al. 2017). A point mass or a body with zero
    thickness (``J`` singular) is *not* physical in this strict sense.

    Args:
        block: Dynamic parameters of the body, shape (10,) (see :func:`pseudo_inertia`).
        tolerance: Required margin on the smallest eigenvalue of ``J``, >= 0 (same units
            as the entries of ``J``: [kg m²] for the moment block, [kg] for the mass).
    """
    tolerance = positive_scalar("tolerance", tolerance, allow_zero=True)
    return bool(np.linalg.eigvalsh(pseudo_inertia(block))[0] > tolerance)


def _checked_regressor(regressor: object) -> Regressor:
    if not isinstance(regressor, Regressor):
        raise InvalidArgument(
            "regressor", "an adaptive_interaction.Regressor", _describe(regressor)
        )
    return regressor


def _body_names(regressor: Regressor) -> tuple[str, ...]:
    names = regressor.parameter_names
    return tuple(names[10 * b].rsplit(".", 1)[0] for b in range(regressor.n_inertial // 10))


def nonnegative_indices(regressor: Regressor) -> np.ndarray:
    """Indices in ``π`` of the entries that must be >= 0 (names ending in ``.fv .Ia .fc``)."""
    regressor = _checked_regressor(regressor)
    names = regressor.parameter_names
    return np.array(
        [
            i
            for i in range(regressor.n_inertial, regressor.n_params)
            if names[i].rsplit(".", 1)[-1] in NONNEGATIVE_SUFFIXES
        ],
        dtype=np.intp,
    )


def physical_margin(regressor: Regressor, parameters: ArrayLike) -> FloatArray:
    """Smallest eigenvalue of each body's pseudo-inertia, shape (n_bodies,).

    Positive means physical, zero or negative means not (Wensing et al. 2017). Only the
    inertial blocks are measured; the friction and armature entries are their own margin
    (``parameters[nonnegative_indices(regressor)]`` must be >= 0), and
    :func:`physical_violations` reports both.

    Args:
        regressor: The regressor that defines the layout of ``parameters``.
        parameters: ``π``, shape (n_params,).

    Returns:
        ``λ_min(J_b)`` per moving body, in the units of ``J`` ([kg m²] for realistic links,
        whose smallest eigenvalue lies in the moment block).
    """
    regressor = _checked_regressor(regressor)
    pi = vector("parameters", parameters, regressor.n_params)
    blocks = pi[: regressor.n_inertial].reshape(-1, 10)
    return np.asarray(np.linalg.eigvalsh(_pseudo_inertias(blocks))[:, 0], dtype=np.float64)


def _body_diagnosis(name: str, block: FloatArray, margin: float) -> str:
    m = float(block[0])
    if not m > 0.0:
        return f"{name}: mass {m:.6g} kg is not > 0"
    c = block[1:4] / m
    inertia_origin = _pseudo_inertias(block[None, :])[0, :3, :3]
    # Σ_c = Σ − m c cᵀ has eigenvalues ½(I_i + I_j − I_k) for the principal moments I.
    sigma_com = inertia_origin - m * np.outer(c, c)
    moments = np.linalg.eigvalsh(np.trace(sigma_com) * np.eye(3) - sigma_com)
    return (
        f"{name}: pseudo-inertia not positive definite (smallest eigenvalue {margin:.3g}); "
        f"principal moments about the centre of mass {np.array2string(moments, precision=4)} "
        f"kg m² violate I1 + I2 > I3"
    )


def zero_bodies(parameters: FloatArray, n_bodies: int) -> tuple[int, ...]:
    """Bodies whose ten inertial parameters are all exactly zero in ``parameters``."""
    return tuple(b for b in range(n_bodies) if not np.any(parameters[10 * b : 10 * b + 10]))


def massless_bodies(regressor: Regressor) -> tuple[int, ...]:
    """Bodies the robot's model leaves massless: all ten inertial parameters zero (a link
    without ``<inertial>``, e.g. the middle of two joints that share an origin). Not a
    rigid body (its pseudo-inertia is 0, not positive definite), but a valid URDF link: a
    parameter vector may keep such a body at exactly zero and still be physical."""
    pi = regressor.parameters_of(regressor.model) if regressor.base is None else None
    if pi is None:  # base coordinates have no per-body blocks
        return ()
    return zero_bodies(pi, regressor.n_inertial // 10)


def with_unit_bodies(parameters: FloatArray, bodies: tuple[int, ...] | set[int]) -> FloatArray:
    """A copy of ``parameters`` with each of ``bodies`` replaced by a unit sphere (1 kg,
    radius 1 m), so that a physical check judges the other bodies only."""
    checked = np.array(parameters, dtype=float)
    unit = pin.Inertia.FromSphere(1.0, 1.0).toDynamicParameters()
    for b in bodies:
        checked[10 * b : 10 * b + 10] = unit
    return checked


def physical_violations(
    regressor: Regressor, parameters: ArrayLike, tolerance: float = 0.0
) -> list[str]:
    """Human-readable list of what is not physical in ``π`` (empty when all is well).

    A body is reported when ``λ_min(J_b) <= tolerance`` (with the reason: non-positive
    mass, or principal moments about the centre of mass violating the triangle
    inequality); a friction or armature entry when it is negative. A body the robot's
    model leaves massless (:func:`massless_bodies`) is physical at exactly zero.

    Args:
        regressor: The regressor that defines the layout of ``parameters``.
        parameters: ``π``, shape (n_params,).
        tolerance: Margin on ``λ_min(J_b)``, >= 0 (see :func:`is_physical`).

    Returns:
        Messages such as ``"link3: mass -1 kg is not > 0"`` or ``"joint2.fv = -0.1 < 0"``.
    """
    regressor = _checked_regressor(regressor)
    tolerance = positive_scalar("tolerance", tolerance, allow_zero=True)
    pi = vector("parameters", parameters, regressor.n_params)
    held = set(massless_bodies(regressor)) & set(zero_bodies(pi, regressor.n_inertial // 10))
    margins = physical_margin(regressor, pi)
    messages = [
        _body_diagnosis(name, pi[10 * b : 10 * b + 10], float(margins[b]))
        for b, name in enumerate(_body_names(regressor))
        if not margins[b] > tolerance and b not in held
    ]
    names = regressor.parameter_names
    messages.extend(
        f"{names[i]} = {pi[i]:.6g} < 0" for i in nonnegative_indices(regressor) if pi[i] < 0.0
    )
    return messages
