"""Contact detection from the estimated wrench, with hysteresis, for automatic phase switching.

The estimate ``ĥ`` is the only force information the controller has; the detector turns
its normal component ``n·ĥ`` into a contact state with two thresholds and a dwell time:
contact is declared once ``n·ĥ > on_force`` has held for ``dwell_time``, and lost once
``n·ĥ < off_force`` has held for ``dwell_time`` (``off_force < on_force``: a force between
the two never toggles the state, so noise on ``ĥ`` cannot make the phase chatter).

In a scenario (:attr:`~adaptive_interaction.simulation.Scenario.contact_detection`), out
of contact the reference approaches the surface along ``n`` at ``approach_speed`` (a
guarded move) and the controller runs ``free_phase``; on contact the phase becomes the
task's and the force loop (19) takes over from the shift reached (bumpless); on loss of
contact both go back. The estimator must adapt ``ĥ`` out of contact to see the touch, so
``free_phase`` is law (15) by default (``ĥ`` adapts, ``π̂`` held): with law (8) the
parameter block absorbs part of the first contact force during the dwell (the same
ambiguity as a payload's weight, see the README), and the estimate stays biased after.

**Tare.** Any static model error shows up in ``ĥ`` as a force (a 1 % mass error on the
paper's arm is a fraction of a newton, comparable to its 0.8 N task). As with a force
sensor, the detector is zeroed first: during ``tare_time`` the reference holds still, the
estimate settles on the model error's bias ``b``, and from then on detection and the force
loop use ``ĥ − b``. The bias is that of the start configuration; it is exact for a
payload or a gravity error only as long as the configuration changes little.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .._validation import FloatArray, positive_scalar, unit_vector, vector
from ..errors import InvalidArgument, NonFiniteValue
from .phase import Phase


@dataclass(frozen=True)
class ContactDetection:
    """Settings of contact detection and of the guarded approach.

    Attributes:
        on_force: Normal force estimate above which contact is declared [N], > 0.
        off_force: Normal force estimate below which contact is lost [N], in
            ``[0, on_force)``.
        dwell_time: How long a threshold must be crossed before the state changes [s], >= 0.
        approach_speed: Speed of the guarded move toward the surface while out of contact
            [m/s], > 0.
        start_clearance: The task starts this far farther from the surface (along ``−n``)
            than the path's first point [m], >= 0.
        tare_time: Duration of the tare at the task start [s], >= 0 (0: no tare).
        free_phase: Estimation law out of contact: ``"contact"`` (law 15, default) or
            ``"free"`` (law 8); a law that holds ``ĥ`` cannot detect anything.
    """

    on_force: float
    off_force: float
    dwell_time: float = 0.02
    approach_speed: float = 0.002
    start_clearance: float = 0.0
    free_phase: Phase = Phase.CONTACT
    tare_time: float = 1.0

    def __post_init__(self) -> None:
        positive_scalar("contact_detection.on_force", self.on_force)
        positive_scalar("contact_detection.off_force", self.off_force, allow_zero=True)
        if self.off_force >= self.on_force:
            raise InvalidArgument(
                "contact_detection.off_force",
                f"a force below on_force = {self.on_force} N (hysteresis)",
                self.off_force,
            )
        positive_scalar("contact_detection.dwell_time", self.dwell_time, allow_zero=True)
        positive_scalar("contact_detection.approach_speed", self.approach_speed)
        positive_scalar("contact_detection.start_clearance", self.start_clearance, allow_zero=True)
        positive_scalar("contact_detection.tare_time", self.tare_time, allow_zero=True)
        phase = Phase.parse(self.free_phase, "contact_detection.free_phase")
        if phase not in (Phase.FREE, Phase.CONTACT):
            raise InvalidArgument(
                "contact_detection.free_phase", "a law that adapts ĥ: 'free' or 'contact'", phase
            )
        object.__setattr__(self, "free_phase", phase)

    @classmethod
    def for_force(cls, desired_force: float, **overrides: object) -> ContactDetection:
        """Thresholds at 50 % (on) and 20 % (off) of the desired force ``h_d`` [N] (lower
        thresholds trip on the estimate's transients when the motion starts with a model
        error of 1 %), dwell 50 ms."""
        desired_force = positive_scalar("desired_force", desired_force)
        settings: dict[str, object] = {
            "on_force": 0.5 * desired_force,
            "off_force": 0.2 * desired_force,
            "dwell_time": 0.05,
        }
        known = {f.name for f in dataclasses.fields(cls)}
        for key in overrides:
            if key not in known:
                raise InvalidArgument("overrides", f"settings among {sorted(known)}", repr(key))
        settings.update(overrides)
        return cls(**settings)  # type: ignore[arg-type]


class ContactDetector:
    """The contact state of :class:`ContactDetection`, updated once per control step.

    Args:
        normal: Unit normal into the surface, shape (3,).
        settings: Thresholds and dwell time.

    Attributes:
        in_contact: The current state.
        switches: How many times the state has changed since :meth:`reset`.
        bias: The tare ``b`` (6,) [N, N m], subtracted from ``ĥ`` (zero until :meth:`tare`).
    """

    def __init__(self, normal: FloatArray, settings: ContactDetection) -> None:
        if not isinstance(settings, ContactDetection):
            raise InvalidArgument(
                "settings", "an adaptive_interaction.ContactDetection", type(settings).__name__
            )
        self.normal = unit_vector("normal", normal)
        self.settings = settings
        self.reset()

    def reset(self, in_contact: bool = False) -> None:
        """Set the state (default: out of contact) and clear the dwell timer."""
        self.in_contact = bool(in_contact)
        self.switches = 0
        self._timer = 0.0
        self.bias = np.zeros(6)
        self._tared = np.zeros(6)

    def tare(self, h_hat: FloatArray) -> None:
        """Record ``ĥ`` (6,) out of contact as the bias ``b`` (the zero of the estimate)."""
        self.bias = vector("h_hat", h_hat, 6).copy()

    def tared(self, h_hat: FloatArray) -> FloatArray:
        """``ĥ − b`` (6,), in an internal buffer."""
        if not (
            isinstance(h_hat, np.ndarray) and h_hat.shape == (6,) and h_hat.dtype == np.float64
        ):
            h_hat = vector("h_hat", h_hat, 6)
        return np.subtract(h_hat, self.bias, out=self._tared)

    def update(self, h_hat: FloatArray, dt: float) -> bool:
        """Advance by ``dt`` [s] with the estimate ``ĥ`` (6,) [N, N m] (the bias is
        subtracted here); return the state."""
        if not (isinstance(dt, float) and 0.0 < dt < math.inf):
            dt = positive_scalar("dt", dt)
        if not (
            isinstance(h_hat, np.ndarray) and h_hat.shape == (6,) and h_hat.dtype == np.float64
        ):
            h_hat = vector("h_hat", h_hat, 6)
        # Python floats: NumPy scalars cost ~10× more.
        (n0, n1, n2), (b0, b1, b2) = self.normal.tolist(), self.bias.tolist()[:3]
        h0, h1, h2 = h_hat.tolist()[:3]
        force = n0 * (h0 - b0) + n1 * (h1 - b1) + n2 * (h2 - b2)
        if not math.isfinite(force):
            raise NonFiniteValue("h_hat", "a finite wrench", f"{h_hat}")
        settings = self.settings
        crossing = force < settings.off_force if self.in_contact else force > settings.on_force
        if not crossing:
            self._timer = 0.0
            return self.in_contact
        self._timer += dt
        if self._timer >= settings.dwell_time - 1e-12:
            self.in_contact = not self.in_contact
            self.switches += 1
            self._timer = 0.0
        return self.in_contact
