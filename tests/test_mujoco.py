"""The MuJoCo plant: the same arm, an independent engine.

Tolerances: the build-time check compares two exact evaluations of the same rigid-body
model (~1e-15 measured, 1e-9 allowed); the contact wrench and MuJoCo's contact joint torque
are two readings of one constraint force (round-off); the static stiffness is exact by
construction up to MuJoCo's impedance floor (1 %); the closed-loop numbers are the plant's
acceptance targets (1 % and 2 % of h_d, 1e-3 rad).
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest

import adaptive_interaction as ai
from adaptive_interaction.errors import InvalidArgument, PlantMismatch
from adaptive_interaction.simulation.build import (
    build_plant,
    build_tracker,
    task_start_configuration,
)

mujoco = pytest.importorskip("mujoco")

from adaptive_interaction.simulation.mujoco import MujocoPlant  # noqa: E402

CHECKED_ROBOTS = ("paper_2dof", "panda", "ur5", "xarm7", "kinova")
#: Scenarios whose URDFs have no dry joint friction: the closed-loop acceptance set.
ACCEPTANCE = ("paper", "panda-table", "ur5-table", "kinova-table")


@pytest.fixture(scope="module")
def scenarios() -> dict[str, ai.Scenario]:
    return {name: ai.scenarios.get(name) for name in ACCEPTANCE}


def start_configuration(scenario: ai.Scenario) -> np.ndarray:
    return task_start_configuration(scenario, build_tracker(scenario))


# ------------------------------------------------------------------------ the model check
@pytest.mark.parametrize("name", CHECKED_ROBOTS)
def test_build_time_check_passes(robots: dict[str, ai.Robot], name: str) -> None:
    plant = MujocoPlant(robots[name], None)
    assert set(plant.check_report) == {"mass_matrix", "bias", "tip"}
    assert max(plant.check_report.values()) < 1e-12
    np.testing.assert_array_equal(plant.q.shape, (robots[name].nq,))


def test_check_names_the_worst_entry(robots: dict[str, ai.Robot]) -> None:
    loaded = robots["panda"].with_payload(0.5)  # its inertia is not in the URDF
    with pytest.raises(PlantMismatch, match=r"panda\+payload.*mass_matrix\[\d, \d\]: MuJoCo"):
        MujocoPlant(loaded, None)
    assert issubclass(PlantMismatch, ai.errors.ModelError)


def test_payload_inertias_are_written_and_checked(robots: dict[str, ai.Robot]) -> None:
    robot = robots["panda"]
    plant = MujocoPlant(robot, None)
    plant.reset(robot.reference_posture, np.full(robot.nv, 0.1))
    loaded = plant.with_payload(0.5)
    assert max(loaded.check_report.values()) < 1e-12
    np.testing.assert_array_equal(loaded.q, plant.q)
    np.testing.assert_array_equal(loaded.dq, plant.dq)


def test_continuous_joints_round_trip(robots: dict[str, ai.Robot]) -> None:
    robot = robots["kinova"]  # continuous joints: q is (cos, sin)
    plant = MujocoPlant(robot, None)
    q = pin.randomConfiguration(robot.model, -np.ones(robot.nq), np.ones(robot.nq))
    plant.reset(q)
    np.testing.assert_allclose(plant.q, q, atol=1e-14)


def test_an_arm_of_continuous_joints_only_round_trips(robots) -> None:
    """An arm whose every joint is continuous (no angle crosses to MuJoCo as it is: each
    is ``atan2(sin, cos)``) is set and read back, ``q`` to rounding and ``q̇`` exactly; a
    reset without ``q`` starts at Pinocchio's neutral configuration, ``(1, 0)`` on every
    continuous joint (a point of the unit circle), here and on the Kinova."""
    from .arms import load

    robot = load("double-pendulum-continuous")  # example-robot-data's: two continuous joints
    assert (robot.nq, robot.nv) == (4, 2)
    plant = MujocoPlant(robot, None)
    q = pin.randomConfiguration(robot.model, -np.ones(robot.nq), np.ones(robot.nq))
    plant.reset(q, np.array([0.3, -0.2]))
    np.testing.assert_allclose(plant.q, q, rtol=0, atol=1e-14)
    np.testing.assert_array_equal(plant.dq, [0.3, -0.2])
    for arm in (robot, robots["kinova"]):
        plant = MujocoPlant(arm, None)
        np.testing.assert_array_equal(plant.joints.neutral(), pin.neutral(arm.model))
        plant.reset(None)
        np.testing.assert_allclose(plant.q, pin.neutral(arm.model), rtol=0, atol=1e-15)


# --------------------------------------------------------------------------- the contact
def _push(plant: MujocoPlant, robot: ai.Robot, q0: np.ndarray, force: np.ndarray) -> None:
    """Hold the tip against the surface with the Cartesian force ``force`` [N] on top of
    gravity compensation and a joint damping (10 /s), for 4 s."""
    model, data = robot.model, robot.model.createData()
    plant.reset(q0)
    damping = 10.0 * np.diag(pin.crba(model, data, q0))
    for _ in range(4000):
        q, dq = plant.q, plant.dq
        g = pin.computeGeneralizedGravity(model, data, q)
        J = pin.computeFrameJacobian(model, data, q, robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED)
        plant.step(g + J[:3].T @ force - damping * dq, 1e-3)


@pytest.mark.parametrize("name", ["paper", "panda-table"])
def test_static_stiffness_is_the_planes(scenarios: dict[str, ai.Scenario], name: str) -> None:
    scenario = scenarios[name]
    contact, robot = scenario.task.contact, scenario.robot
    plant = MujocoPlant(robot, contact, integrator="implicit-euler", substeps=4)
    push = scenario.task.desired_force
    _push(plant, robot, start_configuration(scenario), push * contact.normal)
    h = plant.contact_wrench()
    penetration = contact.penetration(plant.tip_position())
    assert penetration > 0
    np.testing.assert_allclose(h[:3] @ contact.normal, contact.stiffness * penetration, rtol=1e-2)
    np.testing.assert_allclose(h[:3] @ contact.normal, push, rtol=1e-2)


def test_wrench_convention_matches_mujocos_contact_torque(
    scenarios: dict[str, ai.Scenario],
) -> None:
    """``contact_wrench`` is the wrench on the environment: MuJoCo's contact joint torque
    on the arm is ``−Jᵀ h`` (moment included: friction acts below the tip)."""
    scenario = scenarios["panda-table"]
    robot, contact = scenario.robot, scenario.task.contact
    plant = MujocoPlant(robot, contact, surface_friction=0.5, integrator="implicit-euler")
    push = np.array([1.0, 0.5, 0.0]) + 5.0 * contact.normal  # with a tangential load
    _push(plant, robot, start_configuration(scenario), push)
    h = plant.contact_wrench()
    assert h[:3] @ contact.normal > 4.0
    assert np.linalg.norm(h[:2]) > 0.5 and np.linalg.norm(h[3:]) > 0.0
    data = robot.model.createData()
    J = pin.computeFrameJacobian(
        robot.model, data, plant.q, robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED
    )
    # The Panda has no frictionloss: every constraint force is the contact's.
    contact_torque = plant.data.qfrc_constraint[plant.joints.dof]
    np.testing.assert_allclose(contact_torque, -J.T @ h, atol=1e-9 * np.abs(J.T @ h).max())


def test_the_surface_friction_is_the_plants_and_reported_so(paper_robot: ai.Robot) -> None:
    """MuJoCo's pair friction is set when the plant is built: by default from the contact's
    ``friction``, else from ``surface_friction``, which ``contact`` then reports. A surface
    of another μ is refused: it would be reported but not simulated (the pair friction
    staying 1e-5 for a surface of μ = 0.5)."""
    point = np.array([0.3, 0.0, -0.3])
    plane = ai.simulation.ContactPlane([0.0, 0.0, -1.0], point, 5000.0, friction=0.5)
    plant = MujocoPlant(paper_robot, plane)
    assert plant.contact.friction == 0.5
    np.testing.assert_array_equal(plant.model.pair_friction[0][:2], 0.5)
    overridden = MujocoPlant(paper_robot, plane, surface_friction=0.2)
    assert overridden.contact.friction == 0.2
    np.testing.assert_array_equal(overridden.model.pair_friction[0][:2], 0.2)
    with pytest.raises(InvalidArgument, match="friction μ = 0.5"):
        plant.contact = ai.simulation.ContactPlane([0.0, 0.0, -1.0], point, 5000.0, friction=0.9)
    assert plant.contact.friction == 0.5
    plant.contact = ai.simulation.ContactPlane([0.0, 0.0, -1.0], point + 0.01, 5000.0, friction=0.5)


def test_surface_can_move_and_lose_contact(scenarios: dict[str, ai.Scenario]) -> None:
    scenario = scenarios["panda-table"]
    robot, contact = scenario.robot, scenario.task.contact
    plant = MujocoPlant(robot, contact)
    _push(plant, robot, start_configuration(scenario), 5.0 * contact.normal)
    assert plant.contact_wrench()[:3] @ contact.normal > 4.0
    plant.contact = ai.simulation.ContactPlane(
        contact.normal, contact.point + 0.01 * contact.normal, contact.stiffness
    )
    np.testing.assert_array_equal(plant.contact_wrench(), np.zeros(6))
    plant.contact = None
    np.testing.assert_array_equal(plant.contact_wrench(), np.zeros(6))


# ------------------------------------------------------------------------------ options
def test_scenario_option_validated(scenarios: dict[str, ai.Scenario]) -> None:
    scenario = scenarios["paper"]
    assert scenario.physics.plant == "pinocchio"
    assert scenario.plant_model is scenario.robot
    assert isinstance(build_plant(scenario.replace(plant="mujoco")), MujocoPlant)
    with pytest.raises(InvalidArgument, match=r"plant: expected one of \('pinocchio', 'mujoco'\)"):
        scenario.replace(plant="bullet")


def test_missing_mujoco_is_a_clear_error(
    scenarios: dict[str, ai.Scenario], monkeypatch: pytest.MonkeyPatch
) -> None:
    for module in [m for m in sys.modules if m.startswith("adaptive_interaction.simulation.mu")]:
        monkeypatch.delitem(sys.modules, module)
    monkeypatch.setitem(sys.modules, "mujoco", None)
    with pytest.raises(
        InvalidArgument, match=r'pip install "\.\[mujoco\]" in the checkout, or pip install mujoco'
    ):
        build_plant(scenarios["paper"].replace(plant="mujoco"))


def test_the_package_does_not_import_mujoco() -> None:
    code = "import sys, adaptive_interaction; assert 'mujoco' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


# ------------------------------------------------------------- the closed-loop acceptance
@pytest.mark.slow
@pytest.mark.parametrize("name", ACCEPTANCE)
def test_closed_loop_on_mujoco(scenarios: dict[str, ai.Scenario], name: str) -> None:
    """Over the last second: ``n·ĥ`` within 1 % of h_d of MuJoCo's ``n·h``, ``n·h`` within
    2 % of h_d, joint error below 1e-3 rad."""
    scenario = scenarios[name].replace(plant="mujoco")
    log = ai.simulate(scenario)
    assert log.metadata["plant"] == "mujoco"
    window = log.t >= log.t[-1] - scenario.task.window
    n, h_d = scenario.task.contact.normal, scenario.task.desired_force
    force, estimate = log.h[window, :3] @ n, log.h_hat[window, :3] @ n
    assert np.max(np.abs(estimate - force)) <= 0.01 * h_d
    assert np.max(np.abs(force - h_d)) <= 0.02 * h_d
    model = scenario.robot.model
    pairs = zip(log.q[window], log.q_d[window], strict=True)
    error = [pin.difference(model, q, q_d) for q, q_d in pairs]
    assert np.max(np.abs(error)) < 1e-3


@pytest.mark.slow
def test_cli_run_and_sweep_on_mujoco(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    import json

    from adaptive_interaction.cli import main

    out = tmp_path / "run"
    assert main(["run", "paper", "--plant", "mujoco", "--out", str(out), "--no-progress"]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["plant"] == "mujoco"
    assert abs(metrics["final_normal_force"] - 0.8) <= 0.01 * 0.8
    arguments = ["sweep", "paper", "--runs", "2", "--workers", "2", "--plant", "mujoco"]
    assert main([*arguments, "--out", str(tmp_path), "--no-progress"]) == 0
    summary = json.loads((tmp_path / "sweep-paper-safeguards-mujoco.json").read_text())
    assert summary["summary"]["plant"] == "mujoco" and summary["summary"]["diverged"] == 0
    assert summary["summary"]["drive_error"] == 0.03  # the nominal ranges' drives
    assert "paper on mujoco" in capsys.readouterr().out


@pytest.mark.parametrize("name", ai.scenarios.names())
def test_every_registered_scenario_builds_on_mujoco(name: str) -> None:
    """Each registered scenario gets a MuJoCo plant that passed its build-time check and
    starts where the built-in plant starts."""
    from adaptive_interaction.simulation import build_plant

    scenario = ai.scenarios.get(name)
    mujoco_plant = build_plant(scenario.replace(plant="mujoco"))
    builtin = build_plant(scenario)
    q0 = scenario.robot.reference_posture
    mujoco_plant.reset(q0)
    builtin.reset(q0)
    np.testing.assert_allclose(mujoco_plant.tip_position(), builtin.tip_position(), atol=1e-12)


def test_the_friction_scale_predicts_mujocos_creep(robots: dict[str, ai.Robot]) -> None:
    """MuJoCo's frictionloss is a soft constraint: under a torque f < F_c from rest (no
    gravity) a joint settles at the sliding speed v = f / (F + F_c / v_j), v_j the scale
    :class:`MujocoPlant` reports. Checked per joint of the xArm7 at half its F_c after 3 s
    (the slowest time constant, B_jj / (F + F_c / v_j), is below 0.1 s: settled to 1e-12);
    the steady state is a linear solve of MuJoCo's constraint, so 1e-6 relative is round-off
    with margin. A wrong b, R or F_c would be off by O(1)."""
    plant = MujocoPlant(robots["xarm7"], None)
    m, d = plant.model, plant.data
    m.opt.gravity[:] = 0.0
    friction, damping = robots["xarm7"].model.friction, robots["xarm7"].model.damping
    assert np.all(friction > 0.0)
    for j in range(robots["xarm7"].nv):
        mujoco.mj_resetData(m, d)
        dof = plant.joints.dof[j]
        d.qfrc_applied[:] = 0.0
        d.qfrc_applied[dof] = 0.5 * friction[j]
        for _ in range(3000):
            mujoco.mj_step(m, d)
        expected = 0.5 * friction[j] / (damping[j] + friction[j] / plant.coulomb_velocity[j])
        assert d.qvel[dof] == pytest.approx(expected, rel=1e-6), j


def test_a_joint_without_frictionloss_gets_the_default_scale(robots: dict[str, ai.Robot]) -> None:
    """The Panda's URDF has no Coulomb friction: no friction constraint, the default v_c."""
    plant = MujocoPlant(robots["panda"], None)
    np.testing.assert_array_equal(plant.coulomb_velocity, 0.01)


def test_simulate_gives_the_controller_the_plants_friction_law() -> None:
    """On MuJoCo the controller's smooth sign takes MuJoCo's per-joint scale (recorded in the
    log's metadata); on the built-in plant its own 0.01 rad/s, as before."""
    base = ai.scenarios.get("xarm7-table").replace(task_duration=0.01)
    plant = build_plant(base.replace(plant="mujoco"))
    on_mujoco = ai.simulate(base.replace(plant="mujoco"))
    np.testing.assert_allclose(on_mujoco.metadata["coulomb_velocity"], plant.coulomb_velocity)
    assert min(on_mujoco.metadata["coulomb_velocity"]) < 0.005  # the stiff shoulder joints
    builtin = ai.simulate(base)
    assert builtin.metadata["coulomb_velocity"] == [0.01] * 7


def test_substeps_are_checked_when_set_and_kept_by_a_payload(paper_robot: ai.Robot) -> None:
    """``substeps`` is checked when set as when the plant is made (0 would divide by zero)
    and ``with_payload`` keeps the value set, not the constructor's."""
    plant = MujocoPlant(paper_robot, None)
    with pytest.raises(InvalidArgument, match="substeps"):
        plant.substeps = 0
    plant.substeps = 3
    assert plant.with_payload(0.1).substeps == 3


def test_a_copied_plant_and_a_changed_integrator_are_followed(paper_robot: ai.Robot) -> None:
    """The step reads MuJoCo's arrays, period and integrator from the plant's own model and
    data at every call: a deep copy steps as the original (bit for bit: the same C calls
    on equal states), and an integrator set on ``plant.model.opt`` afterwards is used."""
    import copy

    import mujoco

    plant = MujocoPlant(paper_robot, None)
    plant.reset(np.array([0.3, -1.2]), np.zeros(2))
    twin = copy.deepcopy(plant)
    tau = np.array([1.0, -0.5])
    for _ in range(50):
        plant.step(tau, 1e-3)
        twin.step(tau, 1e-3)
    np.testing.assert_array_equal(twin.q, plant.q)
    np.testing.assert_array_equal(twin.dq, plant.dq)
    euler = copy.deepcopy(plant)
    euler.model.opt.integrator = mujoco.mjtIntegrator.mjINT_EULER
    plant.step(tau, 1e-3)
    euler.step(tau, 1e-3)
    assert not np.array_equal(euler.dq, plant.dq)  # RK4 and Euler differ after one step
    assert euler.data.time == plant.data.time
