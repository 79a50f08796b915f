"""The plant's integrators: the two-joint float RK4 is the stacked NumPy RK4, number for
number.

:class:`TwoJointRK4` claims the same operations in the same order as :class:`StackedRK4`,
so the tests ask for equality, not closeness: a dropped term or a reordered sum shows as
a difference in the last bits. Coulomb friction is the exception: ``math.tanh`` and
NumPy's ``tanh`` are different implementations, which may round differently by one ulp;
that case is held to a few ulps of the state.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.simulation.integrators import StackedRK4
from adaptive_interaction.simulation.run import build_tracker, task_start_configuration

#: A few ulps of a state of order one [rad, rad/s]: what two tanh implementations can differ
#: by after their one-ulp difference goes through aba and four stages.
COULOMB_ULPS = 1e-15


def _robot(coulomb: tuple[float, float] = (0.0, 0.0)) -> ai.Robot:
    """The paper arm with a different viscous friction per joint (its URDF has 0.5 on
    both, so a swapped joint index would not show) and optional Coulomb friction."""
    robot = ai.load_robot("paper_2dof")
    robot.model.damping[:] = [0.5, 0.3]
    robot.model.friction[:] = coulomb
    return robot


def _states(count: int, seed: int = 0):
    """Random ``(q, q̇, u)`` around the paper's contact pose, about half inside the plane."""
    rng = np.random.default_rng(seed)
    scenario = ai.scenarios.get("paper")
    q_contact = task_start_configuration(scenario, build_tracker(scenario))
    for _ in range(count):
        yield (
            q_contact + rng.normal(0.0, 0.02, 2),
            rng.normal(0.0, 0.5, 2),
            rng.normal(0.0, 2.0, 2),
        )


@pytest.mark.parametrize("contact", [True, False], ids=["plane", "free"])
@pytest.mark.parametrize("substeps", [1, 3])
def test_two_joint_float_rk4_is_the_stacked_rk4(contact: bool, substeps: int) -> None:
    surface = ai.scenarios.get("paper").contact if contact else None
    plant = ai.PinocchioPlant(_robot(), surface)
    stacked = StackedRK4(2)
    inside = 0
    for q, dq, tau in _states(200):
        plant.reset(q, dq)
        inside += plant.contact_wrench()[2] != 0.0
        expected = stacked.integrate(q, dq, tau, 1e-3 / substeps, substeps, plant.acceleration)
        plant.step(tau, 1e-3, substeps)
        np.testing.assert_array_equal(plant.q, expected[0])
        np.testing.assert_array_equal(plant.dq, expected[1])
    if contact:  # the states cover both sides of the surface
        assert 20 < inside < 180


def test_two_joint_float_rk4_with_coulomb_friction_is_the_stacked_rk4_to_ulps() -> None:
    plant = ai.PinocchioPlant(_robot(coulomb=(0.3, 0.2)), ai.scenarios.get("paper").contact)
    stacked = StackedRK4(2)
    for q, dq, tau in _states(100, seed=1):
        plant.reset(q, dq)
        expected = stacked.integrate(q, dq, tau, 1e-3, 1, plant.acceleration)
        plant.step(tau, 1e-3)
        np.testing.assert_allclose(plant.q, expected[0], rtol=0, atol=COULOMB_ULPS)
        np.testing.assert_allclose(plant.dq, expected[1], rtol=0, atol=COULOMB_ULPS)


@pytest.mark.parametrize("surface", ["frictional plane", "sphere"])
def test_other_contacts_take_the_stacked_rk4(surface: str) -> None:
    """A frictional plane or a curved surface is not computed in floats: the plant's
    step is then the NumPy RK4 itself."""
    plane = ai.scenarios.get("paper").contact
    contact = (
        dataclasses.replace(plane, friction=0.5)
        if surface == "frictional plane"
        else ai.ContactSphere(plane.point + np.array([0.0, 0.0, -0.5]), 0.5, plane.stiffness)
    )
    plant = ai.PinocchioPlant(_robot(), contact)
    stacked = StackedRK4(2)
    for q, dq, tau in _states(20, seed=2):
        plant.reset(q, dq)
        expected = stacked.integrate(q, dq, tau, 1e-3, 1, plant.acceleration)
        plant.step(tau, 1e-3)
        np.testing.assert_array_equal(plant.q, expected[0])
