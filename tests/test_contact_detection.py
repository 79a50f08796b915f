"""Contact detection as a unit: the documented defaults, the thresholds' hysteresis, the
dwell timer and the tare (the closed-loop switching is in test_robustness.py)."""

from __future__ import annotations

import numpy as np
import pytest

from adaptive_interaction.control import Phase
from adaptive_interaction.control.contact_detection import ContactDetection, ContactDetector
from adaptive_interaction.errors import InvalidArgument, NonFiniteValue

NORMAL = np.array([0.0, 0.6, -0.8])  # not an axis: each component of n·ĥ counts
DT = 1e-3


def _wrench(normal_force: float) -> np.ndarray:
    return np.r_[normal_force * NORMAL, 4.0, -2.0, 9.0]  # moments never count


@pytest.mark.parametrize("desired", [0.8, 25.0])
def test_for_force_defaults_are_50_and_20_percent_and_50_ms(desired: float) -> None:
    """The docstring's thresholds (on at 50 %, off at 20 % of ``h_d``, dwell 50 ms); the
    other settings keep the dataclass defaults."""
    settings = ContactDetection.for_force(desired)
    assert settings.on_force == pytest.approx(0.5 * desired, rel=1e-15)
    assert settings.off_force == pytest.approx(0.2 * desired, rel=1e-15)
    assert settings.dwell_time == 0.05
    assert settings.approach_speed == 0.002
    assert settings.start_clearance == 0.0
    assert settings.tare_time == 1.0
    assert settings.free_phase is Phase.CONTACT


def test_for_force_overrides_replace_single_settings() -> None:
    settings = ContactDetection.for_force(0.8, dwell_time=0.01, free_phase="free")
    assert settings.dwell_time == 0.01 and settings.free_phase is Phase.FREE
    assert settings.on_force == pytest.approx(0.4, rel=1e-15)
    with pytest.raises(InvalidArgument, match="^desired_force: "):
        ContactDetection.for_force(0.0)


def test_dataclass_defaults() -> None:
    settings = ContactDetection(on_force=0.5, off_force=0.0)
    assert settings.dwell_time == 0.02
    assert settings.free_phase is Phase.CONTACT


def test_for_force_detects_after_exactly_50_ms_above_half_the_force() -> None:
    """Closed form of the defaults on the detector: 0.51 h_d must hold 50 steps of 1 ms,
    0.49 h_d never trips; out of contact needs 50 steps below 0.2 h_d, 0.21 h_d never."""
    desired = 0.8
    detector = ContactDetector(NORMAL, ContactDetection.for_force(desired))
    for _ in range(500):
        assert not detector.update(_wrench(0.49 * desired), DT)
    states = [detector.update(_wrench(0.51 * desired), DT) for _ in range(50)]
    assert states == [False] * 49 + [True]
    for _ in range(500):
        assert detector.update(_wrench(0.21 * desired), DT)
    states = [detector.update(_wrench(0.19 * desired), DT) for _ in range(50)]
    assert states == [True] * 49 + [False]
    assert detector.switches == 2


def test_zero_dwell_switches_on_the_first_crossing() -> None:
    detector = ContactDetector(NORMAL, ContactDetection(on_force=0.5, off_force=0.2, dwell_time=0))
    assert not detector.update(_wrench(0.5), DT)  # strictly above on_force
    assert detector.update(_wrench(0.5 + 1e-9), DT)
    assert detector.update(_wrench(0.2), DT)  # strictly below off_force
    assert not detector.update(_wrench(0.2 - 1e-9), DT)


def test_the_dwell_counts_time_not_steps() -> None:
    detector = ContactDetector(
        NORMAL, ContactDetection(on_force=0.5, off_force=0.2, dwell_time=0.01)
    )
    assert not detector.update(_wrench(1.0), 0.004)
    assert not detector.update(_wrench(1.0), 0.004)
    assert detector.update(_wrench(1.0), 0.002)  # 4 + 4 + 2 ms


def test_tare_bias_and_reset() -> None:
    detector = ContactDetector(NORMAL, ContactDetection(on_force=0.5, off_force=0.2, dwell_time=0))
    np.testing.assert_array_equal(detector.bias, np.zeros(6))
    detector.tare(_wrench(3.0))
    np.testing.assert_allclose(detector.bias, _wrench(3.0))
    np.testing.assert_allclose(detector.tared(_wrench(3.25)), np.r_[0.25 * NORMAL, 0, 0, 0])
    assert detector.update(_wrench(3.6), DT)
    assert detector.in_contact and detector.switches == 1
    detector.reset(in_contact=True)
    assert detector.in_contact and detector.switches == 0
    np.testing.assert_array_equal(detector.bias, np.zeros(6))
    assert detector.update(_wrench(0.3), DT)  # between thresholds: stays in contact
    detector.reset()
    assert not detector.in_contact


def test_lists_are_accepted_and_bad_inputs_named() -> None:
    detector = ContactDetector(
        [0, 0, -2], ContactDetection(on_force=0.5, off_force=0.2, dwell_time=0)
    )
    np.testing.assert_allclose(detector.normal, [0, 0, -1])
    assert detector.update([0, 0, -1.0, 0, 0, 0], 1)  # a list and an int dt
    np.testing.assert_allclose(detector.tared([0, 0, -1.0, 0, 0, 0])[2], -1.0)
    with pytest.raises(NonFiniteValue, match="^h_hat: "):
        detector.update(np.r_[np.nan, np.zeros(5)], DT)
    with pytest.raises(InvalidArgument, match="^dt: "):
        detector.update(np.zeros(6), 0.0)
    with pytest.raises(InvalidArgument, match="^h_hat: "):
        detector.tare(np.zeros(5))
    with pytest.raises(InvalidArgument, match="^settings: "):
        ContactDetector(NORMAL, {"on_force": 1.0})  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("field", "kwargs"),
    [
        ("on_force", {"on_force": 0.0, "off_force": 0.0}),
        ("off_force", {"on_force": 0.5, "off_force": -0.1}),
        ("off_force", {"on_force": 0.5, "off_force": 0.5}),
        ("dwell_time", {"on_force": 0.5, "off_force": 0.2, "dwell_time": -1e-3}),
        ("approach_speed", {"on_force": 0.5, "off_force": 0.2, "approach_speed": 0.0}),
        ("start_clearance", {"on_force": 0.5, "off_force": 0.2, "start_clearance": -1.0}),
        ("tare_time", {"on_force": 0.5, "off_force": 0.2, "tare_time": -1.0}),
        ("free_phase", {"on_force": 0.5, "off_force": 0.2, "free_phase": "fixed"}),
    ],
)
def test_invalid_settings_name_the_field(field: str, kwargs: dict[str, object]) -> None:
    with pytest.raises(InvalidArgument, match=f"^contact_detection.{field}: "):
        ContactDetection(**kwargs)  # type: ignore[arg-type]


OBLIQUE = np.array([0.48, 0.6, -0.64])  # every component non-zero (unit: 0.2304+0.36+0.4096)


def test_tare_subtracts_every_component_of_the_bias() -> None:
    """``n·(ĥ − b)`` with n and b non-zero in x, y and z: a bias component added instead
    of subtracted, or read from the wrong axis, changes the state."""
    detector = ContactDetector(OBLIQUE, ContactDetection(on_force=0.5, off_force=0.2, dwell_time=0))
    bias = np.array([2.0, -3.0, 5.0, 1.0, 1.0, 1.0])
    detector.tare(bias)
    assert not detector.update(bias + 0.45 * np.r_[OBLIQUE, 0, 0, 0], DT)  # 0.45 N < 0.5 N
    assert detector.update(bias + 0.55 * np.r_[OBLIQUE, 0, 0, 0], DT)
    for axis in range(3):  # 0.1 N along one axis only: its own share n_i · 0.1
        probe = ContactDetector(
            OBLIQUE, ContactDetection(on_force=0.05, off_force=0.0, dwell_time=0)
        )
        probe.tare(bias)
        push = bias.copy()
        push[axis] += 0.1 * np.sign(OBLIQUE[axis])
        assert probe.update(push, DT) == (0.1 * abs(OBLIQUE[axis]) > 0.05), axis


def test_tared_writes_one_internal_buffer() -> None:
    detector = ContactDetector(NORMAL, ContactDetection(on_force=0.5, off_force=0.2))
    first = detector.tared(_wrench(1.0))
    assert detector.tared(_wrench(2.0)) is first  # no allocation per call
    detector.reset()
    assert detector.tared(_wrench(3.0)) is detector.tared(_wrench(1.0))


def test_the_dwell_timer_restarts_after_a_switch() -> None:
    """Once in contact, leaving needs a full dwell below ``off_force`` again."""
    detector = ContactDetector(
        NORMAL, ContactDetection(on_force=0.5, off_force=0.2, dwell_time=0.01)
    )
    for _ in range(10):
        detector.update(_wrench(1.0), DT)
    assert detector.in_contact
    states = [detector.update(_wrench(0.0), DT) for _ in range(10)]
    assert states == [True] * 9 + [False]


def test_zero_tare_time_and_dwell_are_valid() -> None:
    settings = ContactDetection(on_force=0.5, off_force=0.0, dwell_time=0.0, tare_time=0.0)
    assert settings.tare_time == 0.0 and settings.dwell_time == 0.0


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (
            lambda: ContactDetection(on_force=0.2, off_force=0.3),
            r"contact_detection.off_force: expected a force below on_force = 0.2 N "
            r"\(hysteresis\), got 0.3",
        ),
        (
            lambda: ContactDetection(on_force=0.2, off_force=0.1, free_phase="fixed"),
            r"contact_detection.free_phase: expected a law that adapts ĥ: 'free' or 'contact', "
            r"got Phase.FIXED",
        ),
        (
            lambda: ContactDetection(on_force=0.2, off_force=0.1, free_phase="bogus"),
            r"contact_detection.free_phase: expected one of \[.*\], got 'bogus'",
        ),
        (
            lambda: ContactDetection.for_force(0.8, dwell=1),
            r"overrides: expected settings among \['approach_speed', 'dwell_time', "
            r"'free_phase', 'off_force', 'on_force', 'start_clearance', 'tare_time'\], "
            r"got 'dwell'",
        ),
        (
            lambda: ContactDetector(NORMAL, 3),
            r"settings: expected an adaptive_interaction.ContactDetection, got int",
        ),
        (
            lambda: ContactDetector([0, 0, 0], ContactDetection(0.5, 0.2)),
            r"normal: expected a non-zero 3-vector",
        ),
        (
            lambda: ContactDetector(NORMAL, ContactDetection(0.5, 0.2)).update(
                np.r_[np.nan, np.zeros(5)], DT
            ),
            r"h_hat: expected a finite wrench, got \[nan 0. 0. 0. 0. 0.\]",
        ),
        (
            lambda: ContactDetector(NORMAL, ContactDetection(0.5, 0.2)).update(np.zeros(3), DT),
            r"h_hat: expected a vector of shape \(6,\)",
        ),
        (
            lambda: ContactDetector(NORMAL, ContactDetection(0.5, 0.2)).tared(np.zeros(3)),
            r"h_hat: expected a vector of shape \(6,\)",
        ),
        (
            lambda: ContactDetector(NORMAL, ContactDetection(0.5, 0.2)).update(
                np.zeros(6), float("inf")
            ),
            r"dt: expected a finite number",
        ),
    ],
)
def test_messages_name_the_argument_what_was_expected_and_what_came(make, message) -> None:
    with pytest.raises(InvalidArgument, match=f"^{message}"):
        make()


def test_a_reassigned_normal_is_the_one_the_detector_reads() -> None:
    """The normal force is computed from ``detector.normal`` at each update (a cached copy
    would ignore a reassigned normal)."""
    detector = ContactDetector(np.array([0.0, 0.0, -1.0]), ContactDetection.for_force(10.0))
    detector.normal = np.array([0.0, 0.0, 1.0])
    push = np.array([0.0, 0.0, 6.0, 0.0, 0.0, 0.0])  # 6 N along the new normal
    for _ in range(100):
        detector.update(push, 1e-3)
    assert detector.in_contact
