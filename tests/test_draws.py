"""Seeded noise and jitter drawn in blocks (``simulation/draws.py``) are the per-step draws.

The sensor and the rate jitter draw a block of steps at a time. NumPy's ``Generator``
fills arrays element by element from its stream, so the numbers must be exactly those of
one call per step; equality is asserted (across a block boundary), not closeness.
"""

from __future__ import annotations

import numpy as np

from adaptive_interaction.simulation.draws import BLOCK_STEPS
from adaptive_interaction.simulation.faults import Disturbances, Faults
from adaptive_interaction.simulation.sensing import Sensor


def test_sensor_noise_in_blocks_is_the_per_step_stream() -> None:
    """Across a block boundary: the noise equals one ``rng.normal`` per step and part."""
    sensor = Sensor(0.0, 1e-3, 2e-2, seed=7)
    rng = np.random.default_rng(7)
    q, dq = np.array([0.3, -1.1]), np.array([0.2, 0.1])
    for _ in range(BLOCK_STEPS + 5):
        measured_q, measured_dq = sensor.measure(q, dq)
        np.testing.assert_array_equal(measured_q, q + rng.normal(0.0, 1e-3, 2))
        np.testing.assert_array_equal(measured_dq, dq + rng.normal(0.0, 2e-2, 2))


def test_sensor_with_velocity_noise_only_draws_only_velocities() -> None:
    sensor = Sensor(1e-4, 0.0, 2e-2, seed=3)
    rng = np.random.default_rng(3)
    q, dq = np.array([0.31234, -1.1]), np.array([0.2, 0.1])
    for _ in range(50):
        measured_q, measured_dq = sensor.measure(q, dq)
        np.testing.assert_array_equal(measured_q, np.round(q / 1e-4) * 1e-4)
        np.testing.assert_array_equal(measured_dq, dq + rng.normal(0.0, 2e-2, 2))


def test_rate_jitter_in_blocks_is_the_per_step_stream() -> None:
    disturbances = Disturbances(Faults(rate_jitter=0.2), seed=5, plant=None)
    rng = np.random.default_rng([5, 1])
    for _ in range(BLOCK_STEPS + 5):
        expected = 1e-3 * (1.0 + 0.2 * float(rng.uniform(-1, 1)))
        assert disturbances.period(1e-3) == expected


def test_sensor_with_position_noise_only_draws_only_positions() -> None:
    sensor = Sensor(1e-4, 1e-3, 0.0, seed=4)
    rng = np.random.default_rng(4)
    q, dq = np.array([0.31234, -1.1]), np.array([0.2, 0.1])
    for _ in range(50):
        measured_q, measured_dq = sensor.measure(q, dq)
        noisy = q + rng.normal(0.0, 1e-3, 2)
        np.testing.assert_array_equal(measured_q, np.round(noisy / 1e-4) * 1e-4)
        assert measured_dq is dq  # no velocity noise: the same array


def test_noise_switched_on_mid_run_is_drawn_from_then_on() -> None:
    """A sensor whose position noise is switched on after its first reading draws it
    from then on (a new block), instead of failing on the old block's layout."""
    sensor = Sensor(0.0, 0.0, 2e-2, seed=6)
    q, dq = np.array([0.3, -1.1]), np.array([0.2, 0.1])
    sensor.measure(q, dq)
    sensor.position_noise = 1e-3
    measured_q, _ = sensor.measure(q, dq)
    assert np.all(measured_q != q) and np.all(np.abs(measured_q - q) < 1e-2)


def test_a_noise_level_changed_mid_run_takes_effect_at_once() -> None:
    """Not after the block drawn at the old level (500 readings at 1e-3)."""
    sensor = Sensor(0.0, 1e-3, 0.0, seed=8)
    q, dq = np.zeros(2), np.zeros(2)
    sensor.measure(q, dq)
    sensor.position_noise = 1.0
    readings = np.array([sensor.measure(q, dq)[0] for _ in range(500)])
    # 1000 draws of unit deviation: the spread of their deviation is 2.2 %, 10 % is 4.5 of it.
    assert 0.9 < readings.std() < 1.1


def test_an_ideal_sensor_given_noise_mid_run_measures_with_it() -> None:
    """A sensor made without noise or quantisation, then given them, measures with them
    (whether it is ideal is read at each measurement, not kept from its making)."""
    sensor = Sensor(0.0, 0.0, 0.0, seed=2)
    q, dq = np.array([0.3037, -1.1012]), np.array([0.2, 0.1])
    assert sensor.measure(q, dq)[0] is q
    sensor.resolution = 0.01
    sensor.velocity_noise = 1e-3
    measured_q, measured_dq = sensor.measure(q, dq)
    np.testing.assert_allclose(measured_q, [0.3, -1.1], atol=1e-15)  # on the 0.01 grid
    assert np.all(measured_dq != dq) and np.all(np.abs(measured_dq - dq) < 1e-2)
