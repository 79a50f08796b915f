"""``S``, the wrench selection (rows of ``J``, expansion of ``ĥ_S``), and two refusals:
``NoTaskFound``'s message, ``offline_identification`` without a free motion."""

from __future__ import annotations

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.analysis.identification import offline_identification
from adaptive_interaction.dynamics.wrench import WrenchSelection
from adaptive_interaction.errors import NoTaskFound, UnreachableTarget


@pytest.mark.parametrize(
    ("names", "rows", "contiguous"),
    [(("fx", "fy", "fz"), [0, 1, 2], True), (("fz", "fx"), [2, 0], False),
     (("fx", "fz", "my"), [0, 2, 4], False)],
)  # fmt: skip
def test_select_and_expand(names, rows, contiguous):
    """``select`` is ``J[rows]`` (a view of ``J`` for contiguous rows, else written into
    ``out``); ``expand`` puts ``values`` in those components and zeros elsewhere."""
    selection = WrenchSelection(names)
    jacobian = np.arange(6 * 7, dtype=float).reshape(6, 7)
    out = np.full((len(rows), 7), np.nan)
    picked = selection.select(jacobian, out)
    np.testing.assert_array_equal(picked, jacobian[rows])
    assert np.shares_memory(picked, jacobian) is contiguous
    assert (picked is out) is not contiguous
    values = np.array([1.5, -2.0, 3.25])[: len(rows)]
    expected = np.zeros(6)
    expected[rows] = values
    np.testing.assert_array_equal(selection.expand(values), expected)  # a new 6-vector
    buffer = np.full(6, 7.0)  # stale entries are cleared
    assert selection.expand(values, buffer) is buffer
    np.testing.assert_array_equal(buffer, expected)


def test_no_task_found_names_the_robot_and_keeps_the_last_failure():
    last = UnreachableTarget(1.5, np.array([0.1, 0.2, 0.3]), 0.02, "outside the workspace")
    error = NoTaskFound("myarm", 12, last)
    assert isinstance(error, UnreachableTarget) and isinstance(error, ValueError)
    assert (error.tried, error.last) == (12, last)
    assert (error.time, error.residual) == (1.5, 0.02)
    np.testing.assert_array_equal(error.target, last.target)
    message = str(error)
    assert message.startswith("robot: no start pose for myarm's contact task among 12 tried")
    assert f"the last failed with: {last}" in message
    assert message.endswith("(name another --tip-frame, or --lock fewer joints)")


def test_offline_identification_needs_a_free_motion():
    scenario = ai.scenarios.get("paper")  # the paper's task alone: no free phase
    log = ai.simulate(scenario.replace(task_duration=0.01))
    with pytest.raises(ai.InvalidArgument) as info:
        offline_identification(log, scenario)
    assert str(info.value) == (
        "scenario: expected a two-phase scenario (with a free motion), got paper"
    )


def test_controller_refuses_a_string_wrench_before_the_default_gains():
    """``wrench="fz"`` is one name, not a sequence: refused by name with the tuple it
    meant, before the default gains iterate it (which would split it into "f", "z")."""
    regressor = ai.Regressor(ai.load_robot("paper_2dof"))
    with pytest.raises(ai.InvalidArgument, match=r"wrench: .*one component: \('fz',\)"):
        ai.AdaptiveInteractionController(regressor, wrench="fz")
