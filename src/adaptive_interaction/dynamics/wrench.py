"""The selection ``S`` of eqs. (3)–(4): which wrench components are estimated.

Components are named ``"fx" "fy" "fz" "mx" "my" "mz"``: the wrench the robot exerts on the
environment at the tip frame, world-aligned axes, in the order of Pinocchio's spatial force
``[f; m]``. ``S`` (r × 6) picks the estimated ones; ``S J`` are the matching rows of the tip
Jacobian.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import FloatArray, vector
from ..errors import InvalidArgument, NotObservable
from ..robot import WRENCH_COMPONENTS


def wrench_indices(components: tuple[str, ...] | list[str]) -> tuple[int, ...]:
    """Indices in ``[fx, fy, fz, mx, my, mz]`` of the named wrench components (order kept).

    Raises:
        InvalidArgument: A name is unknown, repeated, or the selection is empty.
    """
    if not isinstance(components, (tuple, list)) or len(components) == 0:
        hint = (
            (f" (one component: ({components!r},))" if components in WRENCH_COMPONENTS
             else " (a tuple of names, e.g. ('fx', 'fz'))")
            if isinstance(components, str)
            else ""
        )  # fmt: skip
        raise InvalidArgument(
            "wrench",
            f"a non-empty sequence of names from {WRENCH_COMPONENTS}{hint}",
            repr(components),
        )
    indices: list[int] = []
    for name in components:
        if name not in WRENCH_COMPONENTS:
            raise InvalidArgument("wrench", f"component names from {WRENCH_COMPONENTS}", repr(name))
        index = WRENCH_COMPONENTS.index(name)
        if index in indices:
            raise InvalidArgument("wrench", "each component at most once", repr(components))
        indices.append(index)
    return tuple(indices)


class WrenchSelection:
    """``S``: the estimated wrench components and the rows of ``J`` they pick.

    Args:
        names: Component names from :data:`~adaptive_interaction.robot.WRENCH_COMPONENTS`
            (order kept; each at most once).
    """

    def __init__(self, names: tuple[str, ...] | list[str]) -> None:
        self.indices = wrench_indices(names)
        self.names: tuple[str, ...] = tuple(names)
        self.size = len(self.indices)
        first = self.indices[0]
        contiguous = self.indices == tuple(range(first, first + self.size))
        #: The rows as a slice when contiguous (``S J`` is then a view), else a list.
        self.rows: slice | list[int] = (
            slice(first, first + self.size) if contiguous else list(self.indices)
        )
        self.index_list = list(self.indices)
        self.gather = np.asarray(self.index_list, dtype=np.intp)  # the rows, to gather them

    def select(self, jacobian: FloatArray, out: FloatArray) -> FloatArray:
        """``S J`` for a (6, nv) ``jacobian``: a view when the rows are contiguous, else
        gathered into ``out`` (r, nv) (the ndarray method: ``np.take``'s wrapper is slower)."""
        if isinstance(self.rows, slice):
            return jacobian[self.rows]
        return jacobian.take(self.gather, axis=0, out=out, mode="clip")

    def expand(self, values: FloatArray, out: FloatArray | None = None) -> FloatArray:
        """The 6-vector with ``values`` (r,) in the selected components, zero elsewhere
        (written into ``out`` (6,) if given)."""
        full = np.zeros(6) if out is None else out
        if out is not None:
            full.fill(0.0)
        full[self.rows] = values  # a slice when the rows are contiguous: no fancy index
        return full

    def part(self, name: str, value: ArrayLike, others_zero: bool) -> FloatArray:
        """``S h`` (r,) of a full 6-vector ``value`` [N, N m] (``S``'s inverse of
        :meth:`expand`), checked as the argument ``name``; with ``others_zero``, the
        components that are not estimated must be zero (a value there would be dropped)."""
        full = vector(name, value, 6)
        if others_zero and np.any(np.delete(full, self.index_list) != 0.0):
            raise InvalidArgument(
                name, f"zero in the components not estimated (estimated: {self.names})", full
            )
        return full[self.index_list]

    def check_count(self, joints: int) -> None:
        """Raise :class:`NotObservable` if more components than ``joints`` are estimated:
        ``S J`` (r, nv) has rank at most nv at every configuration (eq. 18)."""
        if self.size > joints:
            raise NotObservable(
                f"wrench: {self.size} components {list(self.names)} on an arm with "
                f"{joints} joints: at most {joints} are observable (eq. 18); estimate fewer, "
                "e.g. the forces along the task axes"
            )

    def check_observable(self, wrench_jacobian: FloatArray, tolerance: float) -> None:
        """Raise :class:`NotObservable` if ``S J`` (r, nv) loses rank (eq. 18).

        A component whose row of ``S J`` is (nearly) a combination of the others produces
        no tracking error the law (15) can see: its estimate would drift. The message names
        the components and the smallest singular value.
        """
        self.check_count(wrench_jacobian.shape[1])
        U, singular, _ = np.linalg.svd(wrench_jacobian, full_matrices=False)
        smallest = float(singular[-1])
        if smallest < tolerance:
            # The unseen direction of the wrench: the last left singular vector.
            unseen = self.names[int(np.argmax(np.abs(U[:, -1])))]
            raise NotObservable(
                f"wrench: the components {list(self.names)} are not all observable at this "
                f"configuration (smallest singular value of S J = {smallest:.3g} < "
                f"{tolerance:g}, mostly along {unseen}); drop {unseen} from the estimated "
                "components, or start the task away from this pose"
            )


class WrenchJacobian:
    """``S J(q)``: the selected rows of the tip frame's world-aligned Jacobian (r, nv).

    Args:
        model: The robot's model.
        tip: The tip frame's index.
        selection: ``S``.
    """

    def __init__(self, model: pin.Model, tip: int, selection: WrenchSelection) -> None:
        self.model, self.data, self.tip, self.selection = model, model.createData(), tip, selection

    def write(self, q: FloatArray, out: FloatArray) -> FloatArray:
        """``S J(q)`` at a checked ``q`` (nq,): a view of Pinocchio's returned array when the
        rows are contiguous, else gathered into ``out`` (r, nv) (the control step's path)."""
        J = pin.computeFrameJacobian(self.model, self.data, q, self.tip, pin.LOCAL_WORLD_ALIGNED)
        return self.selection.select(J, out)

    def __call__(self, q: ArrayLike) -> FloatArray:
        """``S J(q)`` (r, nv), a new array, at ``q`` (nq,) (checked)."""
        return self.write(
            vector("q", q, self.model.nq), np.empty((self.selection.size, self.model.nv))
        ).copy()

    def observability(self, q: ArrayLike) -> float:
        """Smallest singular value of ``S J(q)`` (pointwise rank behind (18); 0: unobservable)."""
        return smallest_singular_value(self(q))

    def check_observability(self, q: ArrayLike, tolerance: float) -> None:
        """Raise ``NotObservable`` naming the components if ``S J(q)`` loses rank (eq. 18)."""
        self.selection.check_observable(self(q), tolerance)


def smallest_singular_value(matrix: FloatArray) -> float:
    """The smallest singular value of ``matrix`` (e.g. ``S J``: condition (18))."""
    return float(np.linalg.svd(matrix, compute_uv=False)[-1])
