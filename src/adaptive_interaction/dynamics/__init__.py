"""Rigid-body dynamics in regressor form (eq. 2) and the parameter vector ``π`` it multiplies.

Parts (one concept per module):

* :mod:`.layout` — the columns of ``π``: ten inertial parameters per body, friction, armature.
* :mod:`.regressor` — the Slotine–Li regressor ``Y(q, q̇, q̇_r, q̈_r)`` of eq. (2), ``Y π``.
* :mod:`.base_parameters` — the identifiable combinations ``β = E π`` (Gautier's QR method).
* :mod:`.base_columns` — the base columns ``Y_b`` (``Y_b β = Y π``), written allocation-free.
* :mod:`.information` — excitation along a trajectory: column energy, ``mean Yᵀ W Y`` (eq. 12).
* :mod:`.wrench` — the selection ``S`` of the estimated wrench components (eqs. 3–4).
* :mod:`.augmented` — the augmented regressor ``Y_a = [Y, Jᵀ Sᵀ]`` of eq. (4).
* :mod:`.physical` — physical consistency: pseudo-inertias, margins, violations.
* :mod:`.log_cholesky` — the smooth map ``θ ↦ π(θ)`` onto the physical parameters.
* :mod:`.log_cholesky_bodies` — that map's batched per-body arithmetic.
* :mod:`.urdf_export` — identified ``π`` written into a URDF (and SRDF): :func:`write_urdf`.
"""

from .augmented import augmented_regressor
from .base_columns import BaseColumns
from .base_parameters import BaseParameters, FullRegressor, random_configuration
from .information import column_energy, excited_columns, information_matrix
from .layout import BODY_PARAMETER_NAMES, ParameterLayout, body_names, dof_names
from .log_cholesky import LogCholeskyMap, NonnegativeMap
from .physical import (
    NONNEGATIVE_SUFFIXES,
    NonPhysicalParameters,
    is_physical,
    nonnegative_indices,
    physical_margin,
    physical_violations,
    pseudo_inertia,
)
from .regressor import Regressor
from .urdf_export import write_urdf
from .wrench import WrenchSelection, wrench_indices

__all__ = [
    "BODY_PARAMETER_NAMES",
    "NONNEGATIVE_SUFFIXES",
    "BaseColumns",
    "BaseParameters",
    "FullRegressor",
    "LogCholeskyMap",
    "NonPhysicalParameters",
    "NonnegativeMap",
    "ParameterLayout",
    "Regressor",
    "WrenchSelection",
    "augmented_regressor",
    "body_names",
    "column_energy",
    "dof_names",
    "excited_columns",
    "information_matrix",
    "is_physical",
    "nonnegative_indices",
    "physical_margin",
    "physical_violations",
    "pseudo_inertia",
    "random_configuration",
    "wrench_indices",
    "write_urdf",
]
