"""Gains changed during a run (``set_gains``): the period check and a refused step."""

from __future__ import annotations

import numpy as np
import pytest

import adaptive_interaction as ai


def _controller(paper_robot: ai.Robot) -> ai.AdaptiveInteractionController:
    return ai.AdaptiveInteractionController(ai.Regressor(paper_robot), gains=ai.Gains.paper())


def test_a_new_slope_is_checked_against_the_period(paper_robot):
    """``Λ dt ≤ 0.5`` holds for gains set during a run as for the initial ones: Λ = 2000 at
    1 kHz (Λ dt = 2) is refused on the next step, as a new controller refuses it."""
    ctrl, zero = _controller(paper_robot), np.zeros(2)
    ctrl.step(zero, zero, zero, zero, zero, 1e-3)
    ctrl.set_gains(ai.Gains(lam=2000.0))
    with pytest.raises(ai.InvalidArgument, match="dt"):
        ctrl.step(zero, zero, zero, zero, zero, 1e-3)


def test_a_refused_step_does_not_advance_a_blend(paper_robot):
    """20 steps refused for a NaN velocity leave a 10 ms blend of K_D (10 → 40) at its start:
    the first accepted step then moves K_D by one period's share, 3 N m s/rad, not 30."""
    ctrl, zero = _controller(paper_robot), np.zeros(2)
    ctrl.set_gains(ai.Gains(k_d=40.0), blend_time=0.01)
    for _ in range(20):
        with pytest.raises(ai.NonFiniteValue, match="dq"):
            ctrl.step(zero, np.array([np.nan, 0.0]), zero, zero, zero, 1e-3)
    ctrl.step(zero, zero, zero, zero, zero, 1e-3)
    np.testing.assert_allclose(ctrl._schedule.k_d, 13.0, rtol=1e-12)  # 10 + 30 · (1 ms / 10 ms)


def test_an_overflowing_torque_is_named_so(paper_robot):
    """A finite torque whose sum of squares overflows is refused as overflowing, not called
    non-finite (contact phase: no adaptation, the torque is Y π̂ + Jᵀ ĥ + ...). The inputs
    are ordinary; the estimate ĥ = 1e200 N is what overflows (an input of that size is
    refused by name before, since review 7b)."""
    ctrl, zero = _controller(paper_robot), np.zeros(2)
    ctrl.phase = "contact"
    ctrl.h_hat = np.array([1e200, 0.0, 1e200, 0.0, 0.0, 0.0])
    q = np.array([0.3, -1.2])
    with pytest.warns(RuntimeWarning), pytest.raises(ai.NonFiniteTorque, match="an overflowing"):
        ctrl.step(q, zero, q, zero, zero, 1e-3)
