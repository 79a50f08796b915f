"""The contact path on an unknown surface: its motion projected on the estimated tangent plane.

On a known plane the tip reference is the path shifted along the normal by the force loop,
``x_d = p(t) + δx_n n`` (eq. 19). On an unknown or curved surface the path ``p(t)`` is
only a guide to where the tip should go *along* the surface: its height over the surface
is not known, so its motion must not reach the normal direction, or the force loop would
have to integrate it (a path 15° off the surface at 0.1 m/s is a 27 mm/s ramp to reject).

:class:`TangentPlanePath` integrates the reference, with ``P = I − n̂ n̂ᵀ`` the projector on
the estimated tangent plane, every period ``dt``:

``x_d ← x_d + P (Δp + κ dt (p − x_d)) + Δδx_n n̂``,
``ẋ_d = P (ṗ + κ (p − x_d)) + δẋ_n n̂``, ``ẍ_d = P (p̈ + κ (ṗ − ẋ_d)) + δẍ_n n̂``

(``Δ``: the change over the period). The path's motion enters only through its tangential
part, the normal only through the force loop, and the pull ``κ`` (a rate [1/s]) draws the
tangential position onto the normal line of ``p(t)``.

Properties:

* Fixed point: with ``p`` at rest, ``P (p − x_d)`` decays at the rate ``κ``: ``x_d − p``
  becomes parallel to ``n̂``. When ``n̂`` is the surface's normal at the tip, the tip lies
  on the normal line through ``p``: the nearest-point projection of the path on the true
  surface, whatever its shape. While the path moves the tangential position lags it by at
  most ``‖P ṗ − (projection's velocity)‖ / κ`` (on a sphere, the projection of a chord
  moves slower than the chord's tangential part).
* A change of ``n̂`` turns the direction of the next increments and the pull, never moves
  ``x_d`` by itself: the estimate of the normal does not kick the arm (rotating ``x_d =
  p + s n̂`` about ``p`` would move it by ``s Δn̂``, a step that the estimated wrench reads
  as a force and feeds back into ``n̂``).
* The normal depth is the force loop's alone; on a curved surface, moving in the tangent
  plane leaves the surface at second order (a step ``Δs`` off a sphere of radius ``ρ``:
  ``Δs²/2ρ``) and by ``≈ v ∠(n̂, n)`` while ``n̂`` lags, which the loop absorbs.
"""

from __future__ import annotations

import numpy as np

from .._validation import FloatArray, positive_scalar, vector


class TangentPlanePath:
    """The path's motion on the estimated tangent plane, the force loop along ``n̂``
    (module docstring).

    Args:
        pull_rate: ``κ`` [1/s], > 0: how fast the tangential position is drawn onto the
            path's normal line.

    Attributes:
        position: ``x_d`` (3,) [m].
    """

    def __init__(self, pull_rate: float = 2.0) -> None:
        self.pull_rate = positive_scalar("pull_rate", pull_rate)
        self.position = np.zeros(3)
        self._path = np.zeros(3)
        self._shift = 0.0

    def reset(self, start: FloatArray, normal: FloatArray, shift: float = 0.0) -> None:
        """Start on the path's first point ``start`` (3,) [m], shifted by ``shift`` [m]
        along ``normal`` (3,)."""
        self._path = vector("start", start, 3).copy()
        self.position = self._path + float(shift) * vector("normal", normal, 3)
        self._shift = float(shift)

    def reference(
        self,
        path: tuple[FloatArray, FloatArray, FloatArray],
        normal: FloatArray,
        shift: tuple[float, float, float],
        dt: float,
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Advance by ``dt`` [s]; the tip reference ``(x_d, ẋ_d, ẍ_d)`` [m, m/s, m/s²].

        Args:
            path: ``(p, ṗ, p̈)`` of the nominal path at this time, (3,) each.
            normal: ``n̂`` (3,), unit.
            shift: ``(δx_n, δẋ_n, δẍ_n)`` of the force loop (19) [m, m/s, m/s²].
            dt: The period [s].
        """
        position, velocity, acceleration = path
        n, kappa = normal, self.pull_rate
        step = position - self._path + (kappa * dt) * (position - self.position)
        x_d = self.position + step - float(n @ step) * n + (shift[0] - self._shift) * n
        pull = velocity + kappa * (position - x_d)
        dx_d = pull - float(n @ pull) * n + shift[1] * n
        change = acceleration + kappa * (velocity - dx_d)
        ddx_d = change - float(n @ change) * n + shift[2] * n
        self.position, self._path, self._shift = x_d, position.copy(), shift[0]
        return x_d, dx_d, ddx_d
