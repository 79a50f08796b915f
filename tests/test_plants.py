"""The built-in plant and MuJoCo side by side: friction, surfaces and stiffness.

Tolerances are the plants' acceptance targets, relative to the set point h_d.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.analysis.metrics import contact_metrics

PLANTS = ("pinocchio", "mujoco")


def _hold(log: ai.Log, scenario: ai.Scenario) -> np.ndarray:
    return log.t > log.t[-1] - scenario.task.window


@pytest.mark.slow
@pytest.mark.parametrize("plant", PLANTS)
def test_sliding_on_a_frictional_surface(plant):
    """panda-table on μ = 0.3: the tangential estimate is the friction force (the surface's
    drag on the tool) within 2 % of h_d in the hold, and the normal estimate stays within
    5 % of the true force on average while sliding. Measured: 0.4 / 0.5 % and 0.25 / 0.5 %
    (built-in / MuJoCo); the friction force while sliding is 1.39 / 1.43 N (μ f_n = 1.5)."""
    scenario = ai.scenarios.get("panda-table").replace(plant=plant, surface_friction=0.3)
    log = ai.simulate(scenario)
    m = contact_metrics(log, scenario)
    assert m["final_tangential_estimation_error"] <= 0.02
    assert m["slide_normal_estimation_error"] <= 0.05
    n = scenario.task.contact.normal
    sliding_force = np.linalg.norm(log.h[:, :3] - np.outer(log.h[:, :3] @ n, n), axis=1)
    assert sliding_force.max() > 0.25 * scenario.task.desired_force  # friction really acted


@pytest.mark.slow
@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.parametrize("factor", [0.1, 1.0, 20.0])
def test_the_force_loop_holds_on_unknown_stiffness(plant, factor):
    """The rate-damped loop of the table tasks, on a surface 0.1×, 1× and 20× as stiff as
    the controller assumes: hold error at most 1 %, force standard deviation at most 0.5 %
    of h_d (measured ≤ 0.02 % and ≤ 0.01 % on both plants)."""
    base = ai.scenarios.get("panda-table")
    scenario = base.replace(plant=plant, faults=ai.simulation.Faults(stiffness_factor=factor))
    log = ai.simulate(scenario)
    hold, h_d = _hold(log, scenario), scenario.task.desired_force
    force = log.h[hold, :3] @ scenario.task.contact.normal
    assert abs(force.mean() - h_d) <= 0.01 * h_d
    assert force.std() <= 0.005 * h_d


@pytest.fixture(scope="module")
def xarm7_on_mujoco() -> tuple[ai.Scenario, ai.Log]:
    scenario = ai.scenarios.get("xarm7-table").replace(plant="mujoco")
    return scenario, ai.simulate(scenario)


@pytest.mark.slow
def test_dry_joint_friction_is_tracked_and_the_estimate_stays_in_its_bound(xarm7_on_mujoco):
    """xArm7 on MuJoCo's dry joint friction (URDF frictionloss 1 N m per joint): no limit
    cycle (joint error in the hold below 1e-3 rad; measured 9e-5, it was 4.7e-2 with the
    measured-velocity compensation) and the normal estimate within h_bound + 1 % of h_d at
    every step of the hold."""
    scenario, log = xarm7_on_mujoco
    hold, h_d = _hold(log, scenario), scenario.task.desired_force
    n = scenario.task.contact.normal
    assert np.max(np.abs(log.q_d[hold] - log.q[hold])) < 1e-3
    error = np.abs((log.h_hat[hold, :3] - log.h[hold, :3]) @ n)
    bound = np.abs(log.h_bound[hold, :3]) @ np.abs(n)
    assert np.all(error <= bound + 0.01 * h_d)


@pytest.mark.slow
@pytest.mark.slow
def test_dry_joint_friction_mean_error_within_3_percent(xarm7_on_mujoco):
    """The mean hold error under MuJoCo's joint friction, with the controller's smooth sign
    on MuJoCo's own friction law (per-joint v_c, simulation/mujoco/friction.py). Measured
    1.25 % of h_d (6.1 % with the built-in plant's 0.01 rad/s on every joint)."""
    scenario, log = xarm7_on_mujoco
    hold = _hold(log, scenario)
    error = np.abs((log.h_hat[hold, :3] - log.h[hold, :3]) @ scenario.task.contact.normal)
    assert error.mean() <= 0.03 * scenario.task.desired_force


@pytest.mark.parametrize("plant", PLANTS)
def test_a_frictional_contact_plane_keeps_its_friction(plant):
    """One source of truth for the surface's μ: the scenario's option, else the plane's own,
    on both plants and under a stiffness fault (which keeps it)."""
    from adaptive_interaction.simulation import build_plant

    base = ai.scenarios.get("panda-table")
    c = base.task.contact
    plane = ai.simulation.ContactPlane(c.normal, c.point, c.stiffness, friction=0.3)
    for scenario in (
        base.replace(plant=plant, contact=plane),
        base.replace(plant=plant, contact=plane, faults=ai.simulation.Faults(stiffness_factor=2.0)),
    ):
        built = build_plant(scenario)
        friction = (
            built.contact.friction if plant == "pinocchio" else built.options["surface_friction"]
        )
        assert friction == 0.3


def _stiff_light_arm(tmp_path, dynamics: str = '<dynamics damping="1.5"/>') -> ai.Robot:
    """LIGHT_3R with 1.5 N m s/rad of viscous friction on its 0.1 kg last link: about
    λ_max(B⁻¹ F) = 4.5e3 /s, beyond RK4's stability at 1 ms (as Tiago's wrist, 4.4e3 /s)
    (or with the ``<dynamics>`` element given, on that joint)."""
    from .small_arms import LIGHT_3R

    text = LIGHT_3R.replace(
        '<limit lower="-2.5" upper="2.5" effort="5" velocity="5"/></joint>\n'
        '  <joint name="tool_joint"',
        '<limit lower="-2.5" upper="2.5" effort="5" velocity="5"/>'
        f'{dynamics}</joint>\n  <joint name="tool_joint"',
    )
    assert dynamics in text
    path = tmp_path / "stiff3.urdf"
    path.write_text(text)
    return ai.load_robot(path)


def test_friction_too_stiff_for_rk4_is_warned_with_what_works(tmp_path):
    """The warning's claims hold: RK4 at one step diverges, the substeps it names and the
    implicit integrator hold the arm at rest (no warning either)."""
    import re

    from adaptive_interaction.simulation.friction_stiffness import RK4_STABLE_STEP, friction_rate

    robot = _stiff_light_arm(tmp_path)
    q0 = np.array([0.0, 0.5, 0.5])
    rate, index = friction_rate(robot, q0)
    assert rate * 1e-3 > RK4_STABLE_STEP and robot.joint_names[index] == "j3"
    plant = ai.simulation.PinocchioPlant(robot, None)
    plant.reset(q0)
    stiff = pytest.warns(ai.errors.StiffPlant, match=r"joint 'j3' \(1.5 N m s/rad\)")
    with stiff as record, pytest.raises(ai.errors.SimulationDiverged):
        for _ in range(500):
            plant.step(np.zeros(3), 1e-3)
    message = str(record[0].message)
    # The warning points at the caller's code, not inside the library.
    library = Path(ai.__file__).resolve().parent
    assert library not in Path(record[0].filename).resolve().parents
    # The λ h it quotes (3 significant digits) is the one that diverged.
    claimed = float(re.search(r"λ_max\(B⁻¹ F\) h = (\S+) >", message).group(1))
    assert claimed == pytest.approx(rate * 1e-3, rel=1e-2)
    substeps = int(re.search(r"substeps >= (\d+)", message).group(1))
    # The least count that puts λ h within 90 % of RK4's interval, not just any that does.
    assert rate * 1e-3 / substeps <= 0.9 * RK4_STABLE_STEP < rate * 1e-3 / (substeps - 1)
    for options in ({"substeps": substeps}, {"integrator": "implicit-euler"}):
        plant = ai.simulation.PinocchioPlant(robot, None, **options)
        plant.reset(q0)
        with warnings.catch_warnings():
            warnings.simplefilter("error", ai.errors.StiffPlant)
            for _ in range(500):
                plant.step(np.zeros(3), 1e-3)
        assert np.all(np.isfinite(plant.q)) and np.max(np.abs(plant.dq)) < 50.0


def test_friction_rate_is_the_fastest_decay_of_the_friction(tmp_path):
    """``λ_max(B⁻¹ F)``, compared with the eigenvalues of the non-symmetric ``B⁻¹ F`` (an
    independent route to the same spectrum, to 1e-9 relative): with 0.5 N m s/rad on the
    last joint (every damping below 1), and with the Coulomb law's slope at rest added
    (``F_c / v_c`` = 0.02 / 0.01 = 2 N m s/rad, five times the rate); an arm without
    friction imposes no decay."""
    from adaptive_interaction.control.gains import mass_matrix
    from adaptive_interaction.simulation.friction_stiffness import friction_rate

    from .small_arms import LIGHT_3R

    robot = _stiff_light_arm(tmp_path, '<dynamics damping="0.5" friction="0.02"/>')
    q = np.array([0.0, 0.5, 0.5])
    inverse = np.linalg.inv(mass_matrix(robot, q))
    for coulomb_velocity, friction in ((None, [0.0, 0.0, 0.5]), (0.01, [0.0, 0.0, 2.5])):
        expected = np.max(np.linalg.eigvals(inverse @ np.diag(friction)).real)
        rate, index = friction_rate(robot, q, coulomb_velocity)
        assert rate == pytest.approx(expected, rel=1e-9)
        assert robot.joint_names[index] == "j3"
    path = tmp_path / "plain3.urdf"
    path.write_text(LIGHT_3R)
    assert friction_rate(ai.load_robot(path), q)[0] == 0.0


def test_accurate_integrator_takes_the_fewest_stable_rk4_substeps(tmp_path):
    """``accurate_integrator`` gives RK4 at the fewest substeps that keep λ h within 90 %
    of its interval, λ including the smooth Coulomb law's slope at rest; one step without
    friction; ``None`` beyond 16 substeps (semi-implicit Euler then): 15.5 periods' worth
    of λ h is 16 substeps, 16.5 is too many."""
    from adaptive_interaction.simulation.friction_stiffness import (
        COULOMB_VELOCITY,
        MAX_RK4_SUBSTEPS,
        RK4_STABLE_STEP,
        accurate_integrator,
        friction_rate,
    )

    from .small_arms import LIGHT_3R

    q = np.array([0.0, 0.5, 0.5])
    path = tmp_path / "plain3.urdf"
    path.write_text(LIGHT_3R)
    assert accurate_integrator(ai.load_robot(path), q, 1e-3) == ("rk4", 1)
    robot = _stiff_light_arm(tmp_path, '<dynamics damping="0.5" friction="0.02"/>')
    rate, _ = friction_rate(robot, q, COULOMB_VELOCITY)  # 7.5e3 /s, 1.5e3 of it viscous
    integrator, substeps = accurate_integrator(robot, q, 1e-3)
    assert integrator == "rk4" and substeps > 1
    assert rate * 1e-3 / substeps <= 0.9 * RK4_STABLE_STEP < rate * 1e-3 / (substeps - 1)
    period = 0.9 * RK4_STABLE_STEP / rate  # λ h = 90 % of the interval
    assert MAX_RK4_SUBSTEPS == 16
    assert accurate_integrator(robot, q, 15.5 * period) == ("rk4", 16)
    assert accurate_integrator(robot, q, 16.5 * period) is None


def test_a_stiff_slider_is_named_in_its_own_unit(tmp_path):
    """A prismatic joint's viscous friction is quoted in N s/m: 5 N s/m on the 0.5 kg ram
    of the Cartesian pair is λ = 10 /s, beyond RK4 at a coarse 1 s step."""
    from adaptive_interaction.simulation.friction_stiffness import warn_if_stiff

    from .small_arms import CARTESIAN_XZ

    text = CARTESIAN_XZ.replace(
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="100" velocity="1"/>',
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="100" velocity="1"/>'
        '<dynamics damping="5"/>',
    )
    assert 'damping="5"' in text
    path = tmp_path / "xz.urdf"
    path.write_text(text)
    with pytest.warns(ai.errors.StiffPlant, match=r"joint 'z' \(5 N s/m\) is too stiff"):
        warn_if_stiff(ai.load_robot(path), np.zeros(2), 1.0, 1, "rk4")
