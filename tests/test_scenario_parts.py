"""The scenario's named parts: flat names, validation where defined, clear refusals."""

from __future__ import annotations

import pickle

import pytest

import adaptive_interaction as ai
from adaptive_interaction.simulation import ContactTask, Physics


@pytest.fixture(scope="module")
def paper() -> ai.Scenario:
    return ai.scenarios.get("paper")


def test_flat_names_replace_the_parts_whose_fields_are_read_through_them(paper):
    assert paper.desired_force == paper.task.desired_force == 0.8
    assert paper.contact is paper.task.contact  # the two the public API reads at the top
    with pytest.raises(AttributeError, match="control_rate"):
        paper.control_rate  # noqa: B018 (a part's field is read through its part)
    changed = paper.replace(desired_force=1.5, control_rate=500.0, seed=4)
    assert (changed.task.desired_force, changed.physics.control_rate, changed.seed) == (
        1.5,
        500.0,
        4,
    )
    assert paper.task.desired_force == 0.8  # frozen: the original is untouched
    assert changed.task.path is paper.task.path  # the rest of the part is kept


def test_unknown_names_are_refused_with_the_library_error(paper):
    with pytest.raises(ai.InvalidArgument, match="bogus: expected a field of a Scenario"):
        paper.replace(bogus=1)
    with pytest.raises(ai.InvalidArgument, match="bogus"):
        ai.Scenario.of("x", "y", paper.robot, paper.gains, bogus=1)
    with pytest.raises(AttributeError):
        _ = paper.bogus


def test_each_part_validates_its_own_fields(paper):
    with pytest.raises(ai.InvalidArgument, match="desired_force"):
        paper.replace(desired_force=-1.0)
    with pytest.raises(ai.InvalidArgument, match="physics_substeps"):
        Physics(physics_substeps=0)
    with pytest.raises(ai.InvalidArgument, match="contact"):
        ContactTask(None, 1.0, paper.task.path, 1.0, 1e-3)  # type: ignore[arg-type]
    with pytest.raises(ai.InvalidArgument, match="the task's"):
        ai.Scenario.of("x", "y", paper.robot, paper.gains, desired_force=1.0)


def test_a_scenario_pickles_for_process_pools(paper):
    copy = pickle.loads(pickle.dumps(paper))
    assert copy.task.desired_force == paper.task.desired_force and copy.name == paper.name
