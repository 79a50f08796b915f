"""Online estimate ``n̂`` of the contact normal from the estimated wrench ``ĥ``.

Without friction the environment's reaction is along the normal (eq. 6: ``h = k d n``), so
the estimated force ``f̂ = ĥ[:3]`` points along ``n`` once ``ĥ`` has converged. With Coulomb
friction ``f = f_n n + μ f_n v_t / ‖v_t‖``: the friction part lies along the tangential
velocity ``v_t``, which is orthogonal to ``n``, so removing from ``f̂`` its component along
the tip's *measured* velocity ``v`` (tangential while the tip slides on the surface) leaves
``f_n n``. (Not the reference velocity: that lies in the *estimated* tangent plane, and
removing the force along it would hide exactly the tilt of ``n̂`` along the motion.) The
law, per control period ``dt``:

* with a velocity given and ``‖v‖ > min_speed``: ``f = f̂ − (û·f̂) û``, ``û = v / ‖v‖``;
  else ``f = f̂``;
* gate: if ``n̂·f < min_force``, or if ``m = f / ‖f‖`` is more than ``max_tilt`` from the
  prior, the estimate is held (no update);
* otherwise the unit direction ``m`` is low-passed on the sphere:
  ``n̂ ← (n̂ + α (m − n̂)) / ‖·‖`` with ``α = dt / (τ + dt)``.

**Convergence.** With ``m`` constant (a plane, or a curved surface at rest) and the gate
open (which implies ``∠(n̂, m) < 90°``), ``tan ∠(n̂⁺, m) < (1 − α) tan ∠(n̂, m)``: the
angle error falls geometrically, with time constant ``τ``, to the direction of ``f``. The
estimate is therefore as good as ``ĥ``: its angle error is ``≈ ‖(ĥ − h)_t‖ / (n·h)`` (a
tangential estimation error of 1 % of the normal force: 0.6°). On a surface whose normal
turns as the tip slides at speed ``v`` over a radius ``R``, ``n̂`` lags by ``≈ τ v / R``.

**Failure modes and fallbacks.**

* No contact (``n̂·f < min_force``: free space, a surface out of reach, a tip that lifts
  off): the estimate is held, the prior until the first contact. ``min_force`` must exceed
  what ``ĥ`` reads in free space (model errors and tracking transients read as a force:
  up to 0.4 N at the start of the paper's task), or ``n̂`` turns towards it; a fraction
  of the set point (``0.75 h_d`` in the scenarios) is the natural choice.
* A force far from the prior (``∠(m, prior) > max_tilt``: an impact, a snag, the
  transients of a wrong estimate) is not taken for a normal: the estimate is held. The
  surface's normal must be within ``max_tilt`` of the prior.
* No motion on a frictional surface: static friction can point anywhere in the friction
  cone, so ``f̂`` is off the normal by up to ``atan μ`` and no wrench can tell. With
  ``hold_without_motion`` the estimate is updated only while the tip slides
  (``‖v_t‖ > min_speed``) and held at rest; without it (the default, for frictionless
  surfaces) rest is when it converges best.
* A normal outside the estimated components (the paper's planar arm estimates ``fx, fz``):
  ``ĥ`` is zero in the others, so ``n̂`` is the normal's projection on their span,
  normalised. The prior must lie in that span
  (:func:`~adaptive_interaction.simulation.build.check_normal_is_estimated`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import FloatArray, positive_scalar, unit_vector, vector
from ..errors import InvalidArgument, NonFiniteValue


@dataclass(frozen=True)
class NormalEstimation:
    """Settings of the online normal estimate (module docstring).

    Attributes:
        prior: The controller's initial ``n̂`` (3,), unit, into the surface.
        time_constant: ``τ`` of the low-pass [s], > 0.
        min_force: The gate: ``n̂·f`` below it holds the estimate [N], > 0.
        max_tilt: Largest angle between a measured direction and the prior that updates
            the estimate [rad], in (0, π/2].
        min_speed: Tip speed above which the force's component along the motion
            (friction) is removed [m/s], > 0 (only when a velocity is given).
        hold_without_motion: Update only while the tip slides (frictional surfaces).
        use_velocity: Remove the force's component along the measured tip velocity
            (friction; and the drag that tracking transients put into ``ĥ`` while the
            tip slides, which is along the motion too).
        pull_rate: ``κ`` [1/s] of the path on the estimated tangent plane
            (:class:`~adaptive_interaction.reference.TangentPlanePath`).
    """

    prior: FloatArray
    time_constant: float = 0.05
    min_force: float = 0.1
    max_tilt: float = math.radians(45.0)
    min_speed: float = 1e-3
    hold_without_motion: bool = False
    use_velocity: bool = True
    pull_rate: float = 2.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "prior", unit_vector("prior", self.prior))
        self.prior.flags.writeable = False
        for name in ("time_constant", "min_force", "min_speed", "pull_rate"):
            positive_scalar(name, getattr(self, name))
        if not 0.0 < positive_scalar("max_tilt", self.max_tilt) <= 0.5 * math.pi:
            raise InvalidArgument("max_tilt", "an angle in (0, π/2] [rad]", self.max_tilt)


class NormalEstimator:
    """The low-pass on the friction-free force direction, gated by the force (module
    docstring).

    Args:
        settings: :class:`NormalEstimation`.

    Attributes:
        normal: The current estimate ``n̂`` (3,), unit.
        updated: Whether the last :meth:`update` moved the estimate (the gate was open).
        contact_time: Total time the gate was open [s].
    """

    def __init__(self, settings: NormalEstimation) -> None:
        self.settings = settings
        self._min_cosine = math.cos(settings.max_tilt)
        self.reset()

    def reset(self) -> None:
        """Back to the prior."""
        self.normal = np.array(self.settings.prior, dtype=float)
        self.updated = False
        self.contact_time = 0.0

    def update(
        self, h_hat: FloatArray, dt: float, velocity: FloatArray | None = None
    ) -> FloatArray:
        """One period of the law with the estimated wrench ``h_hat`` (6,) [N, N m] and,
        on frictional surfaces, the tip's measured ``velocity`` (3,) [m/s]; returns ``n̂``
        (3,) (the attribute)."""
        if not (isinstance(h_hat, np.ndarray) and h_hat.shape == (6,)):
            h_hat = vector("h_hat", h_hat, 6)
        if not (isinstance(dt, float) and 0.0 < dt < math.inf):
            dt = positive_scalar("dt", dt)
        force = np.array(h_hat[:3], dtype=float)
        if not np.all(np.isfinite(force)):
            raise NonFiniteValue("h_hat", "a finite wrench", f"{h_hat}")
        settings, n = self.settings, self.normal
        sliding = False
        if velocity is not None:
            if not (isinstance(velocity, np.ndarray) and velocity.shape == (3,)):
                velocity = vector("velocity", velocity, 3)
            speed = math.sqrt(float(velocity @ velocity))
            if not math.isfinite(speed):
                raise NonFiniteValue("velocity", "a finite tip velocity", f"{velocity}")
            if speed > settings.min_speed:
                sliding = True
                direction = velocity / speed
                force -= float(direction @ force) * direction
        self.updated = False
        if float(n @ force) >= settings.min_force and (sliding or not settings.hold_without_motion):
            measured = force / math.sqrt(float(force @ force))
            self.updated = float(measured @ settings.prior) >= self._min_cosine
        if self.updated:
            alpha = dt / (settings.time_constant + dt)
            blended = n + alpha * (measured - n)
            self.normal = blended / math.sqrt(float(blended @ blended))
            self.contact_time += dt
        return self.normal
