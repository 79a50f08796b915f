"""One finite but absurd sample in a user's loop: what the default controller and the
recommended safeguards do with it (docs/api.md, "Your own control loop")."""

from __future__ import annotations

import numpy as np

import adaptive_interaction as ai

from .small_arms import LIGHT_3R


def _torques_around_a_glitch(robot: ai.Robot, safeguards: ai.Safeguards | None) -> np.ndarray:
    ctrl = ai.AdaptiveInteractionController(ai.Regressor(robot), safeguards=safeguards)
    q, zero = np.array([0.3, -0.8, 1.2]), np.zeros(3)
    before = ctrl.step(q, zero, q, zero, zero, 1e-3).copy()
    ctrl.step(q, np.array([1e6, 0.0, 0.0]), q, zero, zero, 1e-3)  # an encoder glitch
    after = ctrl.step(q, zero, q, zero, zero, 1e-3).copy()
    return np.array([before, after])


def test_one_glitch_wrecks_the_default_and_not_the_recommended(tmp_path) -> None:
    """A light arm at rest: gravity needs 0.34 N m. One q̇ = 1e6 rad/s sample makes
    the default's estimates absurd: the torque after it is about 2e6 N m. The recommended
    safeguards' torque limit holds adaptation, and the torque after the glitch is the one
    before to rounding (the same state, estimates unchanged)."""
    (tmp_path / "light3.urdf").write_text(LIGHT_3R)
    robot = ai.load_robot(tmp_path / "light3.urdf")
    before, after = _torques_around_a_glitch(robot, None)
    assert np.max(np.abs(before)) < 1.0
    assert 1e6 < np.max(np.abs(after)) < 1e7  # measured 2.1e6
    before, after = _torques_around_a_glitch(robot, ai.Safeguards.recommended(ai.Regressor(robot)))
    np.testing.assert_allclose(after, before, rtol=0, atol=1e-12)
