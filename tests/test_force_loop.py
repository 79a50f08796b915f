"""The outer force loop (eq. 19) as a unit: its integral, both anti-windup bounds, the sign
of the shift's acceleration, the rate damping and the guarded approach.

Every expected value is the docstring's formula evaluated by hand; comparisons are exact up
to the rounding of one multiply-add (``rel=1e-12``) unless stated.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import adaptive_interaction as ai

NORMAL = (0.0, 0.6, -0.8)  # not an axis: a swapped or dropped component shows


def _wrench(normal_force: float, tangential: float = 0.0) -> np.ndarray:
    """A wrench with ``n·f = normal_force`` and a tangential part ⟂ n of size ``tangential``."""
    n = np.array(NORMAL)
    t = np.array([1.0, 0.0, 0.0])  # ⟂ NORMAL
    return np.r_[normal_force * n + tangential * t, 5.0, -7.0, 3.0]  # moments are ignored


def _loop(**overrides: float) -> ai.ForceLoop:
    settings = {"desired_force": 0.8, "gain": 0.004, "max_shift": 0.001, **overrides}
    return ai.ForceLoop(NORMAL, **settings)  # type: ignore[arg-type]


def test_normal_force_is_the_projection_on_n() -> None:
    loop = _loop()
    assert loop.normal_force(_wrench(1.3, tangential=9.0)) == pytest.approx(1.3, rel=1e-12)
    assert loop.normal_force([0.0, 1.0, 1.0, 0, 0, 0]) == pytest.approx(0.6 - 0.8, rel=1e-12)


def test_update_integrates_the_force_error() -> None:
    """``δẋ = k_f (h_d − n·ĥ)`` and ``δx ← δx + δẋ dt`` (explicit Euler)."""
    loop = _loop()
    dt = 0.01
    assert loop.update(_wrench(0.3), np.zeros(6), dt) == pytest.approx(0.004 * 0.5 * dt)
    assert loop.shift_rate == pytest.approx(0.004 * 0.5, rel=1e-12)
    loop.update(_wrench(1.8), np.zeros(6), dt)  # 1 N above h_d: backs off
    assert loop.shift == pytest.approx(0.004 * 0.5 * dt - 0.004 * 1.0 * dt, rel=1e-12)
    assert loop.shift_rate == pytest.approx(-0.004, rel=1e-12)


def test_acceleration_is_minus_gain_times_the_force_rate() -> None:
    """``δẍ_n = −k_f n·ĥ̇``: a rising force estimate decelerates the shift (its sign is
    the reference's feed-forward; a flipped sign would push harder as the force grows)."""
    loop = _loop(rate_gain=0.0)
    loop.update(_wrench(0.8), _wrench(2.0), 1e-3)  # on target, force rising at 2 N/s
    assert loop.shift_acceleration == pytest.approx(-0.004 * 2.0, rel=1e-12)
    loop.update(_wrench(0.8), _wrench(-0.5), 1e-3)
    assert loop.shift_acceleration == pytest.approx(0.004 * 0.5, rel=1e-12)


def test_rate_damping_subtracts_gain_times_the_force_rate() -> None:
    """``δẋ_n = k_f (h_d − n·ĥ) − k_v n·ĥ̇``; the acceleration keeps ``−k_f n·ĥ̇`` only."""
    loop = _loop(rate_gain=1e-4)
    loop.update(_wrench(0.3), _wrench(2.0), 1e-3)
    assert loop.shift_rate == pytest.approx(0.004 * 0.5 - 1e-4 * 2.0, rel=1e-12)
    assert loop.shift_acceleration == pytest.approx(-0.004 * 2.0, rel=1e-12)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_both_bounds_hold_and_stop_the_integrator(sign: float) -> None:
    """Out of contact (``n·ĥ = 0``) the shift grows to ``+max_shift``; pressing too hard it
    falls to ``−max_shift``. At either bound rate and acceleration are zero (anti-windup)."""
    loop = _loop()
    force = 0.0 if sign > 0 else 10.0  # error +0.8 N or −9.2 N
    for _ in range(2000):
        loop.update(_wrench(force), _wrench(1.0), 1e-2)
        assert abs(loop.shift) <= loop.max_shift
    assert loop.shift == sign * loop.max_shift
    assert loop.shift_rate == 0.0 and loop.shift_acceleration == 0.0


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_no_windup_the_shift_leaves_a_bound_on_the_first_reversed_error(sign: float) -> None:
    """Conditional integration: after a long time at a bound, one step of reversed error
    moves the shift inward by exactly ``k_f · error · dt`` (a wound-up integrator would
    stay at the bound for as long as it was held there)."""
    loop = _loop()
    force, reversed_force = (0.0, 1.8) if sign > 0 else (10.0, 0.3)
    for _ in range(5000):
        loop.update(_wrench(force), np.zeros(6), 1e-2)
    shift = loop.update(_wrench(reversed_force), np.zeros(6), 1e-2)
    expected = sign * 0.001 + 0.004 * (0.8 - reversed_force) * 1e-2
    assert shift == pytest.approx(expected, rel=1e-12)
    assert sign * loop.shift_rate < 0  # moving inward


def test_reset_sets_a_shift_at_rest_within_the_bound() -> None:
    loop = _loop()
    loop.update(_wrench(0.0), _wrench(1.0), 0.1)
    loop.reset(-0.0005)
    assert (loop.shift, loop.shift_rate, loop.shift_acceleration) == (-0.0005, 0.0, 0.0)
    loop.reset()
    assert loop.shift == 0.0
    for bad in (0.002, -0.0011, float("nan"), True, "0"):
        with pytest.raises(ai.InvalidArgument, match="^shift: "):
            loop.reset(bad)  # type: ignore[arg-type]


def test_approach_ramps_to_the_speed_then_holds_it_and_stops_at_the_bound() -> None:
    """The guarded move: the rate rises by ``speed / ramp_time · dt`` per step to ``speed``,
    the acceleration is the rate's finite difference, and the shift stops at ``max_shift``."""
    loop = _loop(max_shift=0.01)
    speed, ramp, dt = 0.002, 0.2, 0.01
    rates = []
    for _ in range(30):
        loop.approach(speed, dt, ramp_time=ramp)
        rates.append(loop.shift_rate)
    steps = np.arange(1, 31)
    np.testing.assert_allclose(rates, np.minimum(speed, speed / ramp * dt * steps), rtol=1e-12)
    assert loop.shift_acceleration == 0.0  # at constant speed
    expected_shift = dt * sum(rates)
    assert loop.shift == pytest.approx(expected_shift, rel=1e-12)
    loop.reset(0.0)
    loop.approach(speed, dt, ramp_time=ramp)
    assert loop.shift_acceleration == pytest.approx(speed / ramp, rel=1e-12)
    for _ in range(2000):
        loop.approach(speed, dt)
    assert loop.shift == 0.01 and loop.shift_rate == 0.0 and loop.shift_acceleration == 0.0


def test_bad_inputs_name_the_argument() -> None:
    loop = _loop()
    with pytest.raises(ai.InvalidArgument, match="^dt: "):
        loop.update(np.zeros(6), np.zeros(6), 0.0)
    with pytest.raises(ai.NonFiniteValue, match="^h_hat: "):
        loop.update(np.r_[np.nan, np.zeros(5)], np.zeros(6), 1e-3)
    with pytest.raises(ai.NonFiniteValue, match="^h_hat: "):
        loop.update(np.zeros(6), np.r_[np.inf, np.zeros(5)], 1e-3)
    with pytest.raises(ai.InvalidArgument, match="^wrench: "):
        loop.normal_force(np.zeros(3))
    with pytest.raises(ai.InvalidArgument, match="^speed: "):
        loop.approach(0.0, 1e-3)
    with pytest.raises(ai.InvalidArgument, match="^ramp_time: "):
        loop.approach(0.001, 1e-3, ramp_time=0.0)
    with pytest.raises(ai.InvalidArgument, match="^dt: "):
        loop.approach(0.001, -1e-3)
    for name, kwargs in (
        ("gain", {"gain": 0.0}),
        ("max_shift", {"max_shift": -1.0}),
        ("desired_force", {"desired_force": -0.1}),
        ("rate_gain", {"rate_gain": -1e-4}),
    ):
        with pytest.raises(ai.InvalidArgument, match=f"^{name}: "):
            _loop(**kwargs)
    with pytest.raises(ai.InvalidArgument, match="^normal: "):
        ai.ForceLoop((0, 0, 0), 0.8, 0.004, 0.001)


def test_the_bound_itself_is_inside() -> None:
    """``|δx_n| ≤ max_shift``: a step landing exactly on either bound is not saturated (its
    rate is kept). 0.5 × fl(0.002) = fl(0.001) exactly: power-of-two scaling."""
    loop = ai.ForceLoop(NORMAL, desired_force=0.5, gain=1.0, max_shift=0.001)
    assert loop.update(np.zeros(6), np.zeros(6), 0.002) == 0.001
    assert loop.shift_rate == 0.5
    loop = ai.ForceLoop(NORMAL, desired_force=0.0, gain=1.0, max_shift=0.001)
    assert loop.update(_wrench(0.5), np.zeros(6), 0.002) == -0.001
    assert loop.shift_rate == -0.5
    loop.reset(0.001)  # the bound is a valid shift
    loop.reset(-0.001)
    loop.reset(0.0)
    for _ in range(6):  # 0.2 mm a step: past the bound on the 6th, held there at rest
        loop.approach(0.002, 0.1, ramp_time=1e-9)
    assert loop.shift == pytest.approx(0.001) and loop.shift_rate == 0.0
    loop = ai.ForceLoop(NORMAL, desired_force=0.0, gain=1.0, max_shift=0.001)
    loop.approach(0.5, 0.002, ramp_time=1e-9)  # 0.5 m/s × 2 ms: exactly the bound
    assert loop.shift == 0.001 and loop.shift_rate == 0.5


def test_zero_desired_force_and_default_ramp() -> None:
    """``h_d = 0`` is valid (release the contact); the approach's default ramp is 0.2 s."""
    loop = ai.ForceLoop(NORMAL, desired_force=0, gain=0.004, max_shift=0.001)
    assert loop.desired_force == 0.0
    loop.update(_wrench(1.0), np.zeros(6), 0.01)
    assert loop.shift_rate == pytest.approx(-0.004, rel=1e-12)
    loop.reset()
    loop.approach(0.002, 0.01)
    assert loop.shift_rate == pytest.approx(0.002 / 0.2 * 0.01, rel=1e-12)


def test_messages_say_what_was_expected_and_what_came() -> None:
    loop = _loop()
    with pytest.raises(ai.InvalidArgument, match=r"^shift: expected a number within ±0.001 m"):
        loop.reset(0.25)
    with pytest.raises(ai.InvalidArgument, match=r"got 0.25$"):
        loop.reset(0.25)
    with pytest.raises(ai.NonFiniteValue, match=r"^h_hat: expected finite wrenches, got \[nan"):
        loop.update(np.r_[np.nan, np.zeros(5)], np.zeros(6), 1e-3)
    for method in (
        lambda dt: loop.update(np.zeros(6), np.zeros(6), dt),
        lambda dt: loop.approach(0.001, dt),
    ):
        for dt in (0.0, -1e-3):
            with pytest.raises(ai.InvalidArgument, match=rf"^dt: .*got {dt}"):
                method(dt)
        with pytest.raises(ai.NonFiniteValue, match="^dt: "):
            method(float("inf"))
        method(1)  # an int step is a valid step
        method(np.float32(1e-3))


def test_settings_are_checked_when_reassigned() -> None:
    """The schedule reassigns ``normal`` every period on an unknown surface, and a user may
    reassign any setting between updates: each is checked as by the constructor. Unchecked, a NaN
    set point would make the shift NaN silently, a normal of length 2 double ``n·h``, a list
    raise a bare AttributeError."""
    loop = _loop()
    for name, value, match in (
        ("desired_force", math.nan, "desired_force"),
        ("desired_force", -1.0, "desired_force"),
        ("gain", 0.0, "gain"),
        ("max_shift", math.inf, "max_shift"),
        ("rate_gain", -0.1, "rate_gain"),
        ("normal", [0.0, 0.0, -2.0], "normal: expected a finite unit 3-vector"),
        ("normal", [0.0, math.nan, -1.0], "normal"),
    ):
        with pytest.raises(ai.AdaptiveInteractionError, match=match):
            setattr(loop, name, value)
    with pytest.raises(ai.InvalidArgument, match="normal"):
        loop.normal = np.array([0.0, math.nan, -1.0])  # (the fast path for arrays too)
    loop.normal = [0.0, 0.0, -1.0]  # a list of unit length is taken
    assert isinstance(loop.normal, np.ndarray)
    loop.desired_force = 1.0
    wrench = np.array([0.0, 0.0, -0.5, 0.0, 0.0, 0.0])  # n·f = 0.5 N against h_d = 1 N
    assert loop.update(wrench, np.zeros(6), 0.01) == pytest.approx(loop.gain * 0.5 * 0.01)
