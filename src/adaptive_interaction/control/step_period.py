"""The period and the gains a control step runs with, and the maps they shape.

Before each step, :meth:`StepPeriod.prepare` keeps three things current: a running blend
of ``K_D`` and ``Λ`` advances (:class:`~.gain_schedule.GainSchedule`); a new period ``dt``
is checked against ``Λ`` and the damping; and the mixing map (:mod:`.mixing`: its ``K_D``,
``Λ``, ``F̂`` and ``dt``) and the RNEA models of law (15) (:mod:`.frozen_dynamics`) are
rebuilt when what they hold changed. On an unchanged period nothing is recomputed.
"""

from __future__ import annotations

from ..robot import Robot
from .estimate import AugmentedEstimate
from .frozen_dynamics import FrozenParameterDynamics
from .gain_schedule import GainSchedule
from .gains import Gains
from .laws import EuclideanLaw
from .mixing import ErrorMixing, check_finite


class StepPeriod:
    """The gains in force, the last checked period, and the maps built from them.

    Args:
        gains: The initial gains.
        robot: The robot (the period's damping check).
        estimate: The controller's estimate (its ``π̂`` loads the RNEA models).
        mixing: The controller's mixing map.
        frozen: The controller's RNEA models of ``Y π̂``.

    Attributes:
        schedule: The :class:`~.gain_schedule.GainSchedule` (``K_D``, ``Λ`` and a blend).
        gain: Law (8)'s gain, :class:`~.laws.EuclideanLaw` of the gains in force.
        dt: The period of the running step [s], once :meth:`prepare` checked it.
        committed_dt: The period of the last step that succeeded [s].
    """

    def __init__(
        self,
        gains: Gains,
        robot: Robot,
        estimate: AugmentedEstimate,
        mixing: ErrorMixing,
        frozen: FrozenParameterDynamics,
    ) -> None:
        self._sizes = (estimate.n_params, estimate.n_wrench)
        self._estimate, self._mixing, self._frozen = estimate, mixing, frozen
        self.schedule = GainSchedule(gains, robot)
        self.gain = EuclideanLaw(gains, *self._sizes)
        self.dt, self.committed_dt, self._checked = 1.0, 1.0, False

    def set_gains(self, gains: Gains, blend_time: float) -> EuclideanLaw:
        """Make ``gains`` current (``K_D``, ``Λ`` blended over ``blend_time`` [s]); return
        law (8)'s new gain. The next :meth:`prepare` checks its period again."""
        gain = EuclideanLaw(gains, *self._sizes)
        self.schedule.set(gains, blend_time)
        self.gain, self._checked = gain, False
        self.rebuild_mixing()
        return gain

    def prepare(self, dt: float, uses_regressor: bool, inputs: tuple) -> None:
        """Before a step of ``dt`` [s] on ``inputs`` (``q`` first): advance a blend (on
        finite inputs only), check a new period, reload the RNEA models if ``π̂`` changed
        and the law uses them (not ``uses_regressor``)."""
        schedule = self.schedule
        if schedule.blend is not None:
            check_finite(inputs)
            schedule.advance(dt)  # (Λ dt checked first, up to the blend's end)
            self.rebuild_mixing()
        stale = self._frozen.stale and not uses_regressor
        if type(dt) is not float or dt != self.dt or stale or not self._checked:
            dt = self.dt = schedule.checked_period(dt, inputs[0])
            self._checked = schedule.damping_known  # (else again, at a valid q)
            if stale:
                self.refresh_inverse_dynamics()  # π̂ changed: new RNEA models and F̂
            else:
                self._mixing.set_period(dt, self.gain.wrench_scale(dt))

    def rebuild_mixing(self) -> None:
        """The mixing map for the ``K_D``, ``Λ`` in force, ``F̂`` and the period."""
        schedule, dt = self.schedule, self.dt
        self._mixing.rebuild(
            schedule.k_d,
            schedule.lam,
            self._frozen.viscous_friction,
            dt,
            self.gain.wrench_scale(dt),
        )

    def refresh_inverse_dynamics(self) -> None:
        """Write ``π̂`` into the two RNEA models (and ``F̂`` into the mixing map)."""
        self._frozen.load(self._estimate.parameters)
        self.rebuild_mixing()
