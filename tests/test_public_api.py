"""The public API is a contract: the top level holds what a control loop of one's own needs
(about 25 names), everything else is reached by its subpackage, and a name looked up at the
wrong level says where it lives."""

from __future__ import annotations

import importlib

import pytest

import adaptive_interaction as ai

#: The top level: a robot, its regressor, the controller and its parts, the simulation,
#: the scenarios, the sweep, and the errors a caller catches.
TOP_LEVEL = {
    "AdaptiveInteractionController",
    "AdaptiveInteractionError",
    "ForceLoop",
    "FrameNotFound",
    "Gains",
    "InvalidArgument",
    "Log",
    "ModelError",
    "NonFiniteTorque",
    "NonFiniteValue",
    "NotObservable",
    "Phase",
    "Regressor",
    "Robot",
    "RobotNotFound",
    "Safeguards",
    "Scenario",
    "ScenarioNotFound",
    "SimulationDiverged",
    "__version__",
    "errors",
    "load_robot",
    "robot_names",
    "scenarios",
    "simulate",
    "sweep",
}

#: The scenarios' registry and the task builders; tuning constants stay in their modules.
SCENARIOS = {
    "ArmReach",
    "ScenarioFactory",
    "arm_reach",
    "arm_task",
    "describe",
    "get",
    "identification_first",
    "inertia_scaled_gains",
    "names",
    "normal_estimation",
    "paper_identification_random",
    "register",
    "table_identification_scenario",
    "table_scenario",
    "variants",
}


def test_the_top_level_is_what_a_loop_of_ones_own_needs():
    assert set(ai.__all__) == TOP_LEVEL
    assert len(ai.__all__) <= 30
    for name in ai.__all__:
        assert getattr(ai, name) is not None, name


def test_the_scenarios_export_their_registry_and_builders_not_their_constants():
    assert set(ai.scenarios.__all__) == SCENARIOS
    assert not [name for name in ai.scenarios.__all__ if name.isupper()]
    assert ai.scenarios.table.TABLE_FORCE > 0.0  # a constant is read from its module


@pytest.mark.parametrize(
    ("name", "package"),
    [
        ("ContactPlane", "simulation"),
        ("PinocchioPlant", "simulation"),
        ("MomentumObserver", "estimation"),
        ("InverseKinematics", "reference"),
        ("write_urdf", "dynamics"),
        ("DivergingDamping", "errors"),
    ],
)
def test_a_name_outside_the_top_level_says_which_subpackage_holds_it(name, package):
    with pytest.raises(AttributeError, match=rf"adaptive_interaction\.{package}\.{name}"):
        getattr(ai, name)
    assert getattr(getattr(ai, package), name) is not None


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="has no attribute 'no_such_name'$"):
        ai.no_such_name  # noqa: B018


def test_every_subpackage_documents_its_parts_and_exports_what_it_lists():
    for package in ("control", "dynamics", "estimation", "reference", "simulation", "analysis"):
        module = importlib.import_module(f"adaptive_interaction.{package}")
        assert module.__doc__ is not None and "Parts" in module.__doc__, package
        for name in getattr(module, "__all__", ()):
            assert hasattr(module, name), f"{package}.{name}"
