"""benchmarks/floors.py's inlined sequences compute the library's results bit for bit.

The floors are the evidence that the step rows' targets sit below what Python can do with the
same equations; that evidence holds only if each floor does the library's whole arithmetic
(no term left out). Exact equality is the right tolerance: the floors call the same
Pinocchio functions and NumPy operations in the same order on the same buffers' values,
on the same machine, so each rounding is the library's. No timing is asserted here.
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

import adaptive_interaction as ai  # noqa: E402
from adaptive_interaction.control import AdaptiveInteractionController, Gains, Phase  # noqa: E402
from adaptive_interaction.control.laws import LOG_CHOLESKY_TRUST  # noqa: E402
from adaptive_interaction.dynamics.regressor import Regressor  # noqa: E402

from .small_arms import planar_3r  # noqa: E402

#: Single steps with gains chosen for the equations, not for the arm's inertia (the
#: warning is for closed loops: tests/test_gain_changes.py).
pytestmark = pytest.mark.filterwarnings("ignore::adaptive_interaction.errors.DivergingDamping")


@pytest.mark.parametrize("name", ["paper_2dof", "ur5", "panda", "xarm7"])
def test_each_floor_equals_the_library_over_successive_steps(name):
    """Three calls in lockstep: the steps adapt (π̂ in free, θ and π̂ = π(θ) with
    log-Cholesky, ĥ in contact), so equality on the second and third calls also checks the
    floors' commits; the safeguarded step runs its leakage, box, ball and torque test on
    every call. The xArm7 has Coulomb and viscous columns, the Panda viscous only, the paper
    arm neither."""
    built = floors.build(harness.scene_robot(name))
    inlined = {
        "regressor": built.regressor,
        "step free": built.step_free,
        "step log-Cholesky": built.step_log_cholesky,
        "step contact": built.step_contact,
        "step safeguarded": built.step_safeguarded,
    }
    for row, floor in inlined.items():
        for _ in range(3):
            expected = np.array(built.library[row](), copy=True)
            np.testing.assert_array_equal(floor(), expected, err_msg=f"{name}: {row}")


def _log_cholesky_pair(regressor, gains, initial_parameters=None):
    """A log-Cholesky controller at the benchmarks' state after one step, and its floor."""
    q, dq, q_d, dq_d, ddq_d = harness._state(regressor.robot)
    ctrl = AdaptiveInteractionController(
        regressor,
        gains=gains,
        phase=Phase.FREE,
        initial_parameters=initial_parameters,
        parametrization="log-cholesky",
    )
    ctrl.step(q, dq, q_d, dq_d, ddq_d, floors.DT)  # the mixing map for DT
    step = lambda: ctrl.step(q, dq, q_d, dq_d, ddq_d, floors.DT)  # noqa: E731
    return ctrl, step, floors.log_cholesky_floor(ctrl, q, dq, q_d, dq_d, ddq_d)


def _planar_arm_with_every_column(tmp_path):
    """The planar 3R with a massless middle link and viscous, armature and Coulomb columns
    that its URDF sets to zero: the map holds a body at zero and clips the friction
    coordinates (``nonnegative="clip"``); every other arm here has neither."""
    path = tmp_path / "planar3r.urdf"
    path.write_text(planar_3r(middle_mass=None))
    regressor = ai.Regressor(
        ai.load_robot(path), viscous_friction=True, armature=True, coulomb_friction=True
    )
    initial = regressor.true_parameters()
    initial[regressor.n_inertial + 1] = 0.02  # one friction entry above zero (it adapts)
    return regressor, initial


@pytest.mark.parametrize(
    "case", ["panda", "xarm7", "panda slow", "xarm7 slow", "planar 3R, massless, clipped"]
)
def test_the_log_cholesky_floor_equals_the_library_in_torque_and_estimates(case, tmp_path):
    """The log-Cholesky floor's torque, ``π̂_a = [π(θ); ĥ; 1]`` and ``θ`` equal the
    library's after one step and after each of twelve, exactly.

    Exact equality is right here because the floor does the library's floating-point
    operations in the library's order on the same machine: the same Pinocchio calls, the
    same NumPy ufuncs and products (``g ⊗ u`` then the (100, 9) product, ``K_θ⁻¹``, the
    trust region's ``max |Δθ|`` and scaling, ``θ + Δθ``, ``exp``, ``u ⊗ u`` then the (100,
    10) product, ``exp`` or ``max(·, 0)`` of the friction coordinates) on operands of the
    same shapes, strides and values, the per-body buffers a fresh ``BodyBatch``'s like the
    controller's map's own. (A deep copy of the map is not such a reference: its buffers
    no longer view one another, so ``exp`` writes where the products do not read, and it
    returns ``π`` of the ``θ`` it was copied at, off by one step's change of ``π``.)

    With Gains' ``K_π = 1`` the Panda's ``Δθ`` reaches the trust region within twelve
    steps (checked), so its scaling is compared too; ``slow`` is the benchmark's
    ``K_π = 1e6``. The planar arm covers a massless body, ``"clip"`` and armature."""
    if case.startswith("planar"):
        regressor, initial = _planar_arm_with_every_column(tmp_path)
        ctrl, library, floor = _log_cholesky_pair(regressor, Gains(), initial)
        assert ctrl._consistent.map.nonnegative == "clip" and ctrl._consistent.map.massless
    else:
        name, _, speed = case.partition(" ")
        gains = Gains(k_pi=1e6) if speed == "slow" else Gains()
        ctrl, library, floor = _log_cholesky_pair(Regressor(harness.scene_robot(name)), gains)
    law, trusted = ctrl._consistent, []
    for k in range(12):
        expected = np.array(library(), copy=True)
        np.testing.assert_array_equal(floor(), expected, err_msg=f"{case}: τ, step {k + 1}")
        pi_hat, theta = floor.estimates()
        np.testing.assert_array_equal(pi_hat, ctrl._estimate.current, err_msg=f"π̂, {k + 1}")
        np.testing.assert_array_equal(theta, law.theta, err_msg=f"{case}: θ, step {k + 1}")
        trusted.append(law._largest_step == LOG_CHOLESKY_TRUST)
    if case == "panda":
        assert any(trusted), "the trust region was not reached: its scaling is untested"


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
