"""The base columns ``Y_b`` of the regressor (eq. 2 in base coordinates ``β = E π``).

A regressor built with ``base`` (:class:`~adaptive_interaction.dynamics.regressor.Regressor`)
evaluates ``Y_b`` (nv, n_base), the base columns of the full ``Y`` (nv, n_full), with
``Y_b β = Y π`` (:mod:`~adaptive_interaction.dynamics.base_parameters`). :class:`BaseColumns`
writes ``Y_b`` or ``Y_bᵀ`` from the parts of ``Y`` without allocating: the control step's
``Y_bᵀ`` gathers the inertial base rows straight from Pinocchio's matrix.
"""

from __future__ import annotations

import numpy as np

from .._validation import FloatArray
from ..errors import InvalidArgument
from .base_parameters import BaseParameters, FullRegressor, IndexArray
from .layout import ParameterLayout


def checked_base(base: bool | BaseParameters, regressor: FullRegressor) -> BaseParameters:
    """The :class:`BaseParameters` a regressor built with ``base`` works in.

    Args:
        base: ``True`` (computed by :meth:`BaseParameters.of` with its defaults) or a
            :class:`BaseParameters` of a regressor with the same full columns.
        regressor: The regressor.

    Raises:
        InvalidArgument: ``base`` is neither, or belongs to other columns.
    """
    if base is True:
        return BaseParameters.of(regressor)
    if not isinstance(base, BaseParameters):
        raise InvalidArgument("base", "True, False or a BaseParameters", repr(base))
    if base.full_names != regressor.full_parameter_names:
        raise InvalidArgument(
            "base",
            f"BaseParameters of a regressor with the columns {regressor.full_parameter_names}",
            f"one with the columns {base.full_names}",
        )
    return base


class BaseColumns:
    """Writes the base columns ``Y_b`` (nv, n_base) of eq. (2), or ``Y_bᵀ``, allocation-free.

    ``Y_b``: the full regressor is written into :attr:`full` (whose off-diagonal friction
    entries stay zero), then its base columns are gathered out of it. ``Y_bᵀ`` (the control
    step's path): the inertial base rows are gathered straight from Pinocchio's matrix and
    the diagonal entries of the friction base rows written in place, as without base.

    Args:
        base: The base parameters (:attr:`BaseParameters.indices` are the columns).
        layout: The layout of the full vector ``π`` (:attr:`BaseParameters.full_names`).

    Attributes:
        indices: Base columns in ``π``, shape (n_base,).
        full: Work buffer of the full ``Y``, shape (nv, n_full).
    """

    def __init__(self, base: BaseParameters, layout: ParameterLayout) -> None:
        nv, n_inertial = layout.nv, layout.n_inertial
        self._layout = layout
        self.indices: IndexArray = np.asarray(base.indices, dtype=np.intp)
        self.full = np.zeros((nv, layout.n_params))
        self._inertial = np.zeros((nv, n_inertial))  # the body columns of Y (C order)
        indices = self.indices
        base_inertial = indices[indices < n_inertial]
        self._n_base_inertial = int(base_inertial.size)
        # Flat indices into Pinocchio's C-ordered (nv, n_inertial) block of the entries of
        # Y_bᵀ's inertial rows: one `take` transposes and selects.
        self._inertial_gather = np.ascontiguousarray(
            np.arange(nv, dtype=np.intp)[None, :] * n_inertial + base_inertial[:, None]
        )
        row_of = {int(column): row for row, column in enumerate(indices)}
        # Per friction block with base columns: (source: 0 q̇_r, 1 q̈_r, 2 Coulomb sign; the
        # first flat index of the block when all of it is base, else the flat indices,
        # DOFs and a buffer of its base entries).
        self._friction_plan: list[tuple[int, int, np.ndarray, np.ndarray, np.ndarray]] = []
        empty = np.zeros(0, dtype=np.intp)
        for source, (enabled, offset) in enumerate(layout.blocks):
            entries = [
                (row_of[offset + i], i) for i in range(nv) if enabled and offset + i in row_of
            ]
            if len(entries) == nv:
                self._friction_plan.append((source, entries[0][0] * nv, empty, empty, empty))
            elif entries:
                positions = np.array([row * nv + i for row, i in entries], dtype=np.intp)
                dofs = np.array([i for _, i in entries], dtype=np.intp)
                self._friction_plan.append((source, -1, positions, dofs, np.zeros(dofs.size)))
        self._friction_values = np.zeros(nv)

    def write(
        self,
        y_inertial: tuple[FloatArray, FloatArray],
        dq: FloatArray,
        dq_r: FloatArray,
        ddq_r: FloatArray,
        out: FloatArray,
        transposed: bool,
    ) -> None:
        """``Y_b`` into ``out`` (nv, n_base), or ``Y_bᵀ`` (n_base, nv) with ``transposed``.

        ``y_inertial = (A, B)`` (each (nv, n_inertial)): the body columns of the full ``Y``
        are ``A − B``; ``out`` has the contract of :meth:`ParameterLayout.write_columns`.
        The ndarray method ``take`` costs a fraction of the ``np.take`` wrapper;
        ``mode="clip"`` keeps it from buffering ``out`` (the indices are valid).
        """
        if transposed:
            y = np.subtract(*y_inertial, out=self._inertial)
            self._write_transposed(y, dq, dq_r, ddq_r, out)
        else:
            self._layout.write_columns(y_inertial, dq, dq_r, ddq_r, self.full, False)
            self.full.take(self.indices, axis=1, out=out, mode="clip")

    def _write_transposed(
        self,
        y_inertial: FloatArray,
        dq: FloatArray,
        dq_r: FloatArray,
        ddq_r: FloatArray,
        out: FloatArray,
    ) -> None:
        """``Y_bᵀ`` into ``out`` (n_base, nv): a gather of the inertial rows, no full ``Yᵀ``
        copy; the friction rows' diagonal entries in place (their other entries stay zero)."""
        y_inertial.take(self._inertial_gather, out=out[: self._n_base_inertial], mode="clip")
        if not self._friction_plan:
            return
        nv = self._layout.nv
        coulomb_sign = self._layout.coulomb_sign
        flat = out.reshape(-1)
        stride = nv + 1
        for source, start, positions, dofs, buffer in self._friction_plan:
            if start >= 0:
                block = flat[start : start + nv * stride : stride]
                if source == 0:
                    block[...] = dq_r
                elif source == 1:
                    block[...] = ddq_r
                else:
                    coulomb_sign(dq_r, out=block)
            else:
                values = (
                    dq_r
                    if source == 0
                    else ddq_r
                    if source == 1
                    else coulomb_sign(dq_r, out=self._friction_values)
                )
                flat[positions] = values.take(dofs, out=buffer, mode="clip")
