"""A limit on the estimation laws, and the composed list a controller applies.

Each safeguard of :class:`~adaptive_interaction.control.safeguards.Safeguards` is one
:class:`Limit`. A step meets its limits at three points, and a limit acts at those it
overrides (the others do nothing):

* :meth:`Limit.restrain`: the increment of an estimate before it is added (the dead zone,
  leakage);
* :meth:`Limit.project_parameters` and :meth:`Limit.project_wrench`: the proposed ``π̂``
  and ``ĥ`` (the parameter box, the wrench balls);
* :meth:`Limit.exceeds` and :meth:`Limit.saturate`: the torque (the torque limit); a step
  whose torque exceeds it does not adapt.

:class:`Limits` holds them in order and calls, at each point, only those that act there,
so a controller without safeguards pays for empty loops only.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..._validation import FloatArray
from ...errors import InvalidArgument


class Limit:
    """One safeguard of the estimation laws; every point is a no-op unless overridden."""

    def restrain(
        self,
        current: FloatArray,
        step: FloatArray,
        reference: FloatArray,
        sigma: FloatArray,
        dt: float,
    ) -> bool:
        """Change the increment ``step`` of ``current`` in place (``reference``: the
        estimate at the start, ``sigma`` (nv,) [rad/s], ``dt`` [s]).

        Returns:
            True when adaptation stops here (the later limits do not restrain).
        """
        return False

    def project_parameters(self, parameters: FloatArray) -> None:
        """Project the proposed ``π̂`` (n_params,) in place."""

    def project_wrench(self, wrench: FloatArray) -> None:
        """Project the proposed ``ĥ`` (r,) [N, N m] in place."""

    def exceeds(self, tau: FloatArray) -> bool:
        """Whether the torque ``tau`` (nv,) [N m] exceeds this limit."""
        return False

    def saturate(self, tau: FloatArray) -> None:
        """Bring ``tau`` (nv,) [N m] within this limit, in place."""


def _acts(limit: Limit, point: str) -> bool:
    """Whether ``limit`` acts at ``point``: its class overrides :class:`Limit`'s no-op."""
    return getattr(type(limit), point) is not getattr(Limit, point)


class Limits:
    """The limits of one controller, applied in order at each point of a step.

    Args:
        limits: The :class:`Limit` objects, in order (a dead zone before leakage: inside
            the zone nothing adapts, leakage included).
        initial_estimates: ``[π̂(0); ĥ(0)]``, shape (p + r,): the reference the laws
            restrain toward.
    """

    def __init__(self, limits: Sequence[Limit], initial_estimates: FloatArray) -> None:
        self.limits = tuple(limits)
        self.initial_estimates = initial_estimates
        self._restraining = [limit for limit in self.limits if _acts(limit, "restrain")]
        self._parameters = [limit for limit in self.limits if _acts(limit, "project_parameters")]
        self._wrench = [limit for limit in self.limits if _acts(limit, "project_wrench")]
        self._torque = [limit for limit in self.limits if _acts(limit, "exceeds")]
        #: Whether a projection can move a proposal (then the increment is recomputed).
        self.projects = bool(self._parameters or self._wrench)
        #: Whether the last step's torque exceeded a limit (and was saturated).
        self.saturated = False

    def restrain(
        self,
        current: FloatArray,
        step: FloatArray,
        reference: FloatArray,
        sigma: FloatArray,
        dt: float,
    ) -> None:
        """Every restraining limit on ``step``, until one stops adaptation."""
        for limit in self._restraining:
            if limit.restrain(current, step, reference, sigma, dt):
                return

    def project_parameters(self, parameters: FloatArray) -> None:
        """Every projection of the proposed ``π̂``, in place."""
        for limit in self._parameters:
            limit.project_parameters(parameters)

    def project_wrench(self, wrench: FloatArray) -> None:
        """Every projection of the proposed ``ĥ``, in place."""
        for limit in self._wrench:
            limit.project_wrench(wrench)

    def exceeds(self, tau: FloatArray) -> bool:
        """Whether ``tau`` exceeds a torque limit (sets :attr:`saturated`)."""
        saturated = False
        for limit in self._torque:
            if limit.exceeds(tau):
                saturated = True
        self.saturated = saturated
        return saturated

    def saturate(self, tau: FloatArray) -> None:
        """Bring ``tau`` within every torque limit, in place."""
        for limit in self._torque:
            limit.saturate(tau)

    def check_inside(self, name: str, parameters: FloatArray) -> None:
        """Raise :class:`InvalidArgument` naming ``name`` if a projection of ``parameters``
        (n_params,) would move them (they leave the parameter box)."""
        for limit in self._parameters:
            moved = parameters.copy()
            limit.project_parameters(moved)
            outside = moved != parameters
            if np.any(outside):
                names = getattr(limit, "names", None)
                where = np.flatnonzero(outside)
                listed = [names[i] for i in where] if names is not None else where.tolist()
                raise InvalidArgument(
                    name, "values within the safeguards' bounds", f"{listed} outside"
                )

    def check_wrench_inside(self, name: str, wrench: FloatArray) -> None:
        """Raise :class:`InvalidArgument` naming ``name`` if a projection of ``wrench``
        (r,) [N, N m] would move it (it leaves a wrench ball)."""
        for limit in self._wrench:
            moved = wrench.copy()
            limit.project_wrench(moved)
            # A projected estimate lies on the sphere to a few ulps (the scaling rounds):
            # it is inside, so that a value read from the controller can be set back.
            if not np.allclose(moved, wrench, rtol=1e-12, atol=0.0):
                raise InvalidArgument(
                    name, f"a wrench within the safeguards' bound {limit}", np.asarray(wrench)
                )
