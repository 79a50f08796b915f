"""``S``, the wrench selection (rows of ``J``, expansion of ``ĥ_S``), and two refusals:
``NoTaskFound``'s message, ``offline_identification`` without a free motion."""

from __future__ import annotations

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.analysis.identification import offline_identification
from adaptive_interaction.dynamics.wrench import WrenchSelection
from adaptive_interaction.errors import NoTaskFound, NotObservable, UnreachableTarget
from adaptive_interaction.robot import WRENCH_COMPONENTS

from .small_arms import LIGHT_3R


@pytest.mark.parametrize(
    ("names", "rows", "contiguous"),
    [(("fx", "fy", "fz"), [0, 1, 2], True), (("fz", "fx"), [2, 0], False),
     (("fx", "fz", "my"), [0, 2, 4], False), (("fy", "fz"), [1, 2], True)],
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


@pytest.mark.parametrize(
    ("value", "expected", "got"),
    [("fz", "a non-empty sequence of names from {} (one component: ('fz',))", "'fz'"),
     ("force", "a non-empty sequence of names from {} (a tuple of names, e.g. ('fx', 'fz'))",
      "'force'"),
     ((), "a non-empty sequence of names from {}", "()"),
     (("fx", "tx"), "component names from {}", "'tx'"),
     (("fz", "fx", "fz"), "each component at most once", "('fz', 'fx', 'fz')")],
)  # fmt: skip
def test_a_bad_selection_is_refused_with_what_was_expected(value, expected, got):
    """A selection that is not a sequence of distinct component names is refused as
    ``wrench``, saying what is expected and showing the offending value (the name, for an
    unknown one); a lone string gets a hint: the tuple it meant when it is a component."""
    with pytest.raises(ai.InvalidArgument) as info:
        WrenchSelection(value)
    assert str(info.value) == f"wrench: expected {expected.format(WRENCH_COMPONENTS)}, got {got}"


def test_h_hat_refuses_a_component_that_is_not_estimated(paper_robot):
    """With ``S = (fx, fz)``, ``ĥ`` is set from a full 6-vector; a force along fy would be
    dropped without a word (``S h`` keeps fx and fz), so it is refused, naming ``h_hat``,
    the estimated components and the value, and ``ĥ`` keeps its value."""
    ctrl = ai.AdaptiveInteractionController(ai.Regressor(paper_robot), wrench=("fx", "fz"))
    ctrl.h_hat = [1.0, 0.0, -3.0, 0.0, 0.0, 0.0]
    np.testing.assert_array_equal(ctrl.h_hat, [1.0, 0.0, -3.0, 0.0, 0.0, 0.0])
    with pytest.raises(ai.InvalidArgument) as info:
        ctrl.h_hat = [1.0, 0.5, -3.0, 0.0, 0.0, 0.0]
    message = str(info.value)
    assert message.startswith(
        "h_hat: expected zero in the components not estimated (estimated: ('fx', 'fz')), got "
    )
    assert "0.5" in message
    np.testing.assert_array_equal(ctrl.h_hat, [1.0, 0.0, -3.0, 0.0, 0.0, 0.0])


def test_more_components_than_joints_are_refused(paper_robot):
    """``S J`` (r, nv) has rank at most nv: three force components on the two-joint arm are
    refused when the controller is made, with the count, the names and what to do."""
    with pytest.raises(NotObservable) as info:
        ai.AdaptiveInteractionController(ai.Regressor(paper_robot), wrench=("fx", "fy", "fz"))
    assert str(info.value) == (
        "wrench: 3 components ['fx', 'fy', 'fz'] on an arm with 2 joints: at most 2 are "
        "observable (eq. 18); estimate fewer, e.g. the forces along the task axes"
    )


def test_a_stretched_arm_cannot_feel_the_force_along_itself(tmp_path):
    """LIGHT_3R stretched along x (q = 0): its joints turn about z and y, so none moves
    the tip along x and the fx row of ``S J`` is exactly zero. With ``S = (fy, fz, fx)``
    the smallest singular value is 0 (to rounding) and the refusal names fx, listed last,
    as the one to drop (the other two are felt); bent, all three are (σ_min = 0.061 at
    (0, 0.5, 0.8), measured)."""
    path = tmp_path / "light3.urdf"
    path.write_text(LIGHT_3R)
    ctrl = ai.AdaptiveInteractionController(
        ai.Regressor(ai.load_robot(path)), wrench=("fy", "fz", "fx")
    )
    stretched = np.zeros(3)
    assert ctrl.observability(stretched) < 1e-12  # a zero row: 0 up to the SVD's rounding
    with pytest.raises(NotObservable) as info:
        ctrl.check_observability(stretched)
    message = str(info.value)
    assert message.startswith(
        "wrench: the components ['fy', 'fz', 'fx'] are not all observable at this "
        "configuration (smallest singular value of S J = "
    )
    assert message.endswith(
        " < 1e-06, mostly along fx); drop fx from the estimated components, or start the "
        "task away from this pose"
    )
    bent = np.array([0.0, 0.5, 0.8])
    assert ctrl.observability(bent) > 0.05
    ctrl.check_observability(bent)
