"""The public API is a contract: every name the package exported at commit 9366155, before
its redesign, still imports from `adaptive_interaction`, and everything in `__all__` exists."""

from __future__ import annotations

import importlib

import pytest

import adaptive_interaction as ai

#: `ai.__all__` at commit 9366155, before the redesign.
BEFORE_THE_REDESIGN = [
    "PARAMETRIZATIONS",
    "WRENCH_COMPONENTS",
    "AdaptiveInteractionController",
    "AdaptiveInteractionError",
    "BaseParameters",
    "ContactDetection",
    "ContactDetector",
    "ContactPlane",
    "Excitation",
    "ExcitationMonitor",
    "ExcitingTrajectory",
    "Faults",
    "ForceLoop",
    "FrameNotFound",
    "Gains",
    "InsufficientExcitation",
    "InvalidArgument",
    "InverseKinematics",
    "LinearPath",
    "Log",
    "LogCholeskyMap",
    "ModelError",
    "MomentumObserver",
    "NonFiniteTorque",
    "NonFiniteValue",
    "NonPhysicalParameters",
    "NotObservable",
    "PayloadChange",
    "Phase",
    "Plant",
    "Regressor",
    "Robot",
    "RobotNotFound",
    "Safeguards",
    "Scenario",
    "ScenarioNotFound",
    "SimulationDiverged",
    "SurfaceStep",
    "SweepResult",
    "UnreachableTarget",
    "Variant",
    "__version__",
    "adaptation_gain",
    "load_robot",
    "physical_margin",
    "physical_violations",
    "robot_names",
    "scenarios",
    "simulate",
    "sweep",
]


@pytest.mark.parametrize("name", BEFORE_THE_REDESIGN)
def test_names_exported_before_the_redesign_still_import(name):
    assert name in ai.__all__
    assert getattr(ai, name) is not None


def test_everything_in_all_exists_and_subpackages_are_reachable():
    for name in ai.__all__:
        assert hasattr(ai, name), name
    for package in ("control", "dynamics", "estimation", "reference", "simulation", "analysis"):
        module = importlib.import_module(f"adaptive_interaction.{package}")
        assert module.__doc__ is not None and "Parts" in module.__doc__, package
        for name in getattr(module, "__all__", ()):
            assert hasattr(module, name), f"{package}.{name}"
