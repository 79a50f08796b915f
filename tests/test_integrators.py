"""The plant's integrators: the two-joint float RK4 is the stacked NumPy RK4, to rounding.

:class:`TwoJointRK4` takes the same operations in the same order as :class:`StackedRK4`,
except where NumPy hands a product to BLAS (the stages' weighted sum, ``Jᵀ f``): there the
kernel the machine picks (FMA or not, its own order of the sums) rounds otherwise, by at
most one ulp of a term (0.5 ulp of ``max(|x|, 1)`` measured over these states with the
Haswell kernel; bit-equal with Prescott). So the states are compared to
:data:`ROUNDING` ``= 8 eps`` of ``max(|x|, 1)``, not bit for bit: a dropped term, a swapped
joint index or a transposed Jacobian moves them by 1e-9 or more, far outside it; a
reassociated sum or ``math.tanh`` for NumPy's (one ulp) is within it and is not caught here.
The states cover both sides of the surface, the paper's plane and a tilted one (whose
normal has two components: a transposed Jacobian shows), a different friction per joint,
and Coulomb friction.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.simulation.build import build_tracker, task_start_configuration
from adaptive_interaction.simulation.integrators import StackedRK4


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


#: Tolerance of the float RK4 against the NumPy one, relative to ``max(|x|, 1)`` (the
#: module docstring: one ulp of BLAS rounding, with margin).
ROUNDING = 8.0 * np.finfo(float).eps


def assert_same_step(actual: tuple, expected: tuple) -> None:
    """``(q, q̇)`` after one step equal to rounding (:data:`ROUNDING`)."""
    for value, reference in zip(actual, expected, strict=True):
        np.testing.assert_allclose(value, reference, rtol=ROUNDING, atol=ROUNDING)


#: The paper arm's tip at the start of its contact path [m] (on the paper's plane).
START_TIP = np.array([0.25, 0.0, -0.297])


def _surface(kind: str) -> ai.simulation.ContactPlane | None:
    plane = ai.scenarios.get("paper").task.contact
    if kind == "tilted":  # the paper's plane turned by 0.4 rad about y, through the start
        normal = np.array([np.sin(0.4), 0.0, -np.cos(0.4)])
        return ai.simulation.ContactPlane(normal, START_TIP, plane.stiffness)
    return plane if kind == "plane" else None


@pytest.mark.parametrize("contact", ["plane", "tilted", "free"])
@pytest.mark.parametrize("substeps", [1, 3])
def test_two_joint_float_rk4_is_the_stacked_rk4(contact: str, substeps: int) -> None:
    surface = _surface(contact)
    plant = ai.simulation.PinocchioPlant(_robot(), surface)
    stacked = StackedRK4(2)
    inside = 0
    for q, dq, tau in _states(200):
        plant.reset(q, dq)
        inside += bool(np.any(plant.contact_wrench() != 0.0))
        expected = stacked.integrate(q, dq, tau, 1e-3 / substeps, substeps, plant.acceleration)
        plant.step(tau, 1e-3, substeps)
        assert_same_step((plant.q, plant.dq), expected)
    if surface is not None:  # the states cover both sides of the surface
        assert 20 < inside < 180


def test_two_joint_float_rk4_with_coulomb_friction_is_the_stacked_rk4() -> None:
    """The Coulomb term, at slow joints where ``tanh(q̇ / v_c)`` is away from saturation."""
    plant = ai.simulation.PinocchioPlant(_robot(coulomb=(0.3, 0.2)), _surface("tilted"))
    stacked = StackedRK4(2)
    for q, dq, tau in _states(2000, seed=1):
        plant.reset(q, dq * 0.01)  # slow joints: tanh(q̇ / v_c) away from its saturation
        expected = stacked.integrate(plant.q, plant.dq, tau, 1e-3, 1, plant.acceleration)
        plant.step(tau, 1e-3)
        assert_same_step((plant.q, plant.dq), expected)


@pytest.mark.parametrize("surface", ["frictional plane", "sphere"])
def test_other_contacts_take_the_stacked_rk4(surface: str) -> None:
    """A frictional plane or a curved surface is not computed in floats: the plant's
    step is then the NumPy RK4 itself: the same operations on one machine, so equal bit
    for bit."""
    plane = ai.scenarios.get("paper").task.contact
    contact = (
        dataclasses.replace(plane, friction=0.5)
        if surface == "frictional plane"
        else ai.simulation.ContactSphere(
            START_TIP - np.array([0.0, 0.0, 0.5]), 0.5, plane.stiffness
        )
    )
    plant = ai.simulation.PinocchioPlant(_robot(), contact)
    stacked = StackedRK4(2)
    inside = 0
    for q, dq, tau in _states(40, seed=2):
        plant.reset(q, dq)
        inside += bool(np.any(plant.contact_wrench() != 0.0))
        expected = stacked.integrate(q, dq, tau, 1e-3, 1, plant.acceleration)
        plant.step(tau, 1e-3)
        np.testing.assert_array_equal(plant.q, expected[0])
        np.testing.assert_array_equal(plant.dq, expected[1])
    assert inside > 5  # the surface's own law is in these steps


@pytest.mark.parametrize("integrator", ["rk4", "implicit-euler"])
@pytest.mark.parametrize("arm", ["paper_2dof", "panda"])
def test_the_tip_is_placed_again_after_a_step(integrator: str, arm: str) -> None:
    """The stages' Jacobian calls move ``data.oMf``: a tip asked for at the same array
    before and after a step, or after a refused step, is the tip of that configuration."""
    robot = ai.load_robot(arm)
    plane = ai.simulation.ContactPlane([0.0, 0.0, -1.0], [0.0, 0.0, 10.0], 1000.0)  # always inside
    plant = ai.simulation.PinocchioPlant(robot, plane, integrator=integrator, substeps=3)
    fresh = ai.simulation.PinocchioPlant(robot, plane)
    q = robot.reference_posture.copy()
    plant.reset(q)
    before = plant.tip_position(q)
    plant.step(np.full(robot.nv, 0.5), 0.01)
    np.testing.assert_array_equal(plant.tip_position(q), before)
    state = plant.q.copy()
    with pytest.raises(ai.SimulationDiverged):
        plant.step(np.full(robot.nv, 1e300), 0.01)
    fresh.reset(state)
    np.testing.assert_array_equal(plant.tip_position(), fresh.tip_position())


def test_an_instance_acceleration_is_integrated() -> None:
    """``plant.acceleration = f`` on a two-joint arm: the step goes through ``f``."""
    plant = ai.simulation.PinocchioPlant(_robot(), _surface("plane"))
    calls = []
    own = plant.acceleration

    def counted(q, dq, tau):
        calls.append(1)
        return own(q, dq, tau)

    plant.acceleration = counted  # type: ignore[method-assign]
    plant.reset(np.array([0.3, 1.2]))
    plant.step(np.zeros(2), 1e-3)
    assert len(calls) == 4  # RK4: four stages


def test_the_coulomb_velocity_can_be_set_and_is_checked() -> None:
    plant = ai.simulation.PinocchioPlant(_robot(coulomb=(0.3, 0.2)), None)
    plant.reset(np.array([0.3, 1.2]), np.array([0.01, -0.02]))
    slow = ai.simulation.PinocchioPlant(_robot(coulomb=(0.3, 0.2)), None, coulomb_velocity=0.1)
    slow.reset(plant.q, plant.dq)
    plant.coulomb_velocity = 0.1
    plant.step(np.zeros(2), 1e-3)
    slow.step(np.zeros(2), 1e-3)
    np.testing.assert_array_equal(plant.dq, slow.dq)
    with pytest.raises(ai.InvalidArgument, match="coulomb_velocity"):
        plant.coulomb_velocity = -1.0


def test_a_callers_configuration_is_placed_every_time() -> None:
    """``tip_position(q)`` and ``contact_wrench(q=q)`` at a caller's array edited in place
    between the calls: each is the tip of the array's values now (a cache keyed on the
    array's identity would give the old tip)."""
    plant = ai.simulation.PinocchioPlant(_robot(), _surface("plane"))
    fresh = ai.simulation.PinocchioPlant(_robot(), _surface("plane"))
    q = np.array([0.3, 1.2])
    plant.tip_position(q)
    plant.contact_wrench(q=q)
    q[0] += 0.3
    fresh.reset(q)
    np.testing.assert_array_equal(plant.tip_position(q), fresh.tip_position())
    np.testing.assert_array_equal(plant.contact_wrench(q=q), fresh.contact_wrench())


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda p: p.contact_wrench(out=np.zeros(5)), "out: expected a float64 array"),
        (lambda p: p.contact_wrench(q=np.array([np.nan, 0.0])), "q: expected finite"),
        (lambda p: p.tip_position([1.0]), "q: expected a vector of shape"),
    ],
)
def test_the_tip_and_wrench_refuse_bad_arguments_by_name(call, message: str) -> None:
    with pytest.raises((ai.InvalidArgument, ai.NonFiniteValue), match=message):
        call(ai.simulation.PinocchioPlant(_robot(), _surface("plane")))


@pytest.mark.parametrize("integrator", ["rk4", "implicit-euler"])
def test_the_plant_simulates_the_model_it_was_built_with(integrator: str) -> None:
    """The plant copies the robot's model when it is built, so an edit to the robot's
    model afterwards reaches none of its parts. Without the copy it would reach some: the
    viscous friction (read through views), not the Coulomb friction (a flag set once) nor,
    after the first implicit step, the implicit model's gravity (dq 0.4779 against 0.4769)."""
    robot = _robot(coulomb=(0.0, 0.0))
    plant = ai.simulation.PinocchioPlant(robot, None, integrator=integrator)
    same = ai.simulation.PinocchioPlant(_robot(coulomb=(0.0, 0.0)), None, integrator=integrator)
    state = (np.array([0.3, 1.2]), np.array([0.4, -0.5]))
    plant.reset(*state)
    same.reset(*state)
    plant.step(np.zeros(2), 1e-3)
    same.step(np.zeros(2), 1e-3)
    robot.model.friction[:] = 2.0
    robot.model.damping[:] = 5.0
    gravity = robot.model.gravity
    gravity.linear = np.zeros(3)
    robot.model.gravity = gravity
    for _ in range(20):
        plant.step(np.zeros(2), 1e-3)
        same.step(np.zeros(2), 1e-3)
    np.testing.assert_array_equal(plant.dq, same.dq)
    assert plant.model is not robot.model


def test_the_plant_checks_its_settings_when_set() -> None:
    """``integrator`` and ``substeps`` are checked when set as when the plant is made (a
    misspelt integrator would run as RK4, ``substeps = 0`` divide by zero), and
    ``with_payload`` keeps a torque limit set on the plant, not the URDF's."""
    plant = ai.simulation.PinocchioPlant(_robot(), None, torque_saturation=True)
    with pytest.raises(ai.InvalidArgument, match="integrator.*'implicit_euler'"):
        plant.integrator = "implicit_euler"
    with pytest.raises(ai.InvalidArgument, match="substeps"):
        plant.substeps = 0
    assert plant.integrator == "rk4" and plant.substeps == 1
    plant.substeps = 4
    plant.torque_limit = np.array([1.0, 2.0])
    loaded = plant.with_payload(0.5)
    np.testing.assert_array_equal(loaded.torque_limit, [1.0, 2.0])
    assert loaded.substeps == 4
