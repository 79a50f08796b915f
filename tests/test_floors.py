"""benchmarks/floors.py's inlined sequences compute the library's results bit for bit.

The floors are the evidence that the step rows' targets sit below what Python can do with the
same equations; that evidence holds only if each floor does the library's whole arithmetic
(no term left out). Exact equality is the right tolerance: the floors call the same
Pinocchio functions and NumPy operations in the same order on the same buffers' values.
No timing is asserted here.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
import doubled_model  # noqa: E402  (the benchmarks are not part of the package)
import floors  # noqa: E402
import harness  # noqa: E402

#: Single steps with gains chosen for the equations, not for the arm's inertia (the
#: warning is for closed loops: tests/test_gain_changes.py).
pytestmark = pytest.mark.filterwarnings("ignore::adaptive_interaction.errors.DivergingDamping")


@pytest.mark.parametrize("name", ["paper_2dof", "ur5", "panda", "xarm7"])
def test_each_floor_equals_the_library_over_successive_steps(name):
    """Three calls in lockstep: the steps adapt (π̂ in free, ĥ in contact), so equality on
    the second and third calls also checks the floors' commits; the safeguarded step runs
    its leakage, box, ball and torque test on every call. The xArm7 has Coulomb and
    viscous columns, the Panda viscous only, the paper arm neither."""
    built = floors.build(harness.scene_robot(name))
    inlined = {
        "regressor": built.regressor,
        "step free": built.step_free,
        "step contact": built.step_contact,
        "step safeguarded": built.step_safeguarded,
    }
    for row, floor in inlined.items():
        for _ in range(3):
            expected = np.array(built.library[row](), copy=True)
            np.testing.assert_array_equal(floor(), expected, err_msg=f"{name}: {row}")


def test_the_plant_floor_equals_the_built_in_plant_in_contact():
    """The inlined RK4 step of the paper's plant gives the library plant's next state bit
    for bit, on a state of the paper run that presses on the surface (the contact term
    included)."""
    from adaptive_interaction import scenarios
    from adaptive_interaction.simulation.build import (
        build_controller,
        build_plant,
        build_tracker,
        task_start_configuration,
    )
    from adaptive_interaction.simulation.run import _Run

    scenario = scenarios.get("paper")
    ctrl, tracker = build_controller(scenario), build_tracker(scenario)
    start = task_start_configuration(scenario, tracker)
    run = _Run(scenario, ctrl, tracker, start, build_plant(scenario))
    for k in range(2500):
        run.step(k, None)
    plant, tau = run.plant, np.array([0.3, -0.2])
    assert plant.contact_wrench()[2] < -0.5  # pressing: the contact term is in the step
    floor = floors.plant_floor(plant, tau, scenario.dt)
    for _ in range(3):
        inlined = floor()  # from the plant's current state
        plant.step(tau, scenario.dt)
        np.testing.assert_array_equal(inlined, np.concatenate((plant.q, plant.dq)))
        floor = floors.plant_floor(plant, tau, scenario.dt)


@pytest.mark.parametrize("name", ["paper_2dof", "panda", "xarm7"])
def test_the_doubled_model_holds_both_regressors_bit_for_bit(name):
    """benchmarks/doubled_model.py times one call on two copies of the arm in place of two
    calls; that is a fair stand-in only if its diagonal blocks are the two regressors
    exactly and its off-diagonal blocks exactly zero (each copy's bodies see only their
    own joints)."""
    model = harness.scene_robot(name).model
    both = doubled_model.doubled(model)
    q1, v1, a1, q2, v2, a2 = doubled_model.states(model)
    data = model.createData()
    first = pin.computeJointTorqueRegressor(model, data, q1, v1, a1).copy()
    second = pin.computeJointTorqueRegressor(model, data, q2, v2, a2).copy()
    stacked = [np.concatenate(pair) for pair in ((q1, q2), (v1, v2), (a1, a2))]
    joined = pin.computeJointTorqueRegressor(both, both.createData(), *stacked)
    n, p = model.nv, first.shape[1]
    np.testing.assert_array_equal(joined[:n, :p], first)
    np.testing.assert_array_equal(joined[n:, p:], second)
    assert not joined[:n, p:].any() and not joined[n:, :p].any()
