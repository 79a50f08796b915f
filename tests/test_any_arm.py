"""The default controller on arms no scenario was tuned for.

The paper's Table 3 (``K_D = 10``) diverges within 4–17 steps on every light arm tried:
``K_D dt / B`` is far above 2 on 1e-3 kg m² wrists. The default gains scale with the
robot's inertia (:meth:`ai.Gains.for_robot`), so every arm below tracks a smooth joint
sinusoid from rest on the built-in plant for 2 s. Bound: 5e-3 rad (the target); measured
1e-4 to 3e-4 rad on all of them, the discretisation error of a 1 kHz loop.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import adaptive_interaction as ai
from adaptive_interaction.robot import example_robot_data_root

from .arms import ARMS
from .arms import load as load_arm

ROBOTS = example_robot_data_root() / "example-robot-data" / "robots"
#: Arms loaded by path, as a user would: (URDF, tip frame, locked joints).
BY_PATH = {
    "so101": ("so_arm_description/urdf/so101.urdf", "gripper", ("gripper",)),
    "asr-twodofs": ("asr_twodof_description/urdf/TwoDofs.urdf", None, ()),
    "double-pendulum": ("double_pendulum_description/urdf/double_pendulum.urdf", None, ()),
    "kinova-by-path": ("kinova_description/robots/kinova.urdf", "j2s6s200_end_effector", ()),
}
NAMED = ("paper_2dof", "panda", "ur3", "ur5", "ur10", "kinova", "xarm7", "z1")


def _robot(name: str, robots: dict[str, ai.Robot]) -> ai.Robot:
    if name in robots:
        return robots[name]
    path, tip, locked = BY_PATH[name]
    return ai.load_robot(ROBOTS / path, tip_frame=tip, locked_joints=locked)


def _track(robot: ai.Robot, seconds: float = 2.0, dt: float = 1e-3) -> float:
    """Final joint error of the default controller on ``q0 + 0.2 (1 − cos 2π 0.5 t)``."""
    model = robot.model
    ctrl = ai.AdaptiveInteractionController(ai.Regressor(robot))
    lower = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -np.pi)
    upper = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, np.pi)
    q0 = robot.reference_posture.copy()
    if robot.nq == robot.nv:
        q0 = np.clip(q0, lower + 0.5, upper - 0.5)
    # Implicit in the joint friction: the xArm7's 10 N m s on light wrists would make an
    # explicit plant diverge by itself at 1 kHz.
    plant = ai.simulation.PinocchioPlant(robot, None, integrator="implicit-euler")
    plant.reset(q0)
    amplitude, omega, ones = 0.2, np.pi, np.ones(robot.nv)
    for k in range(round(seconds / dt)):
        c, s = np.cos(omega * k * dt), np.sin(omega * k * dt)
        q_d = pin.integrate(model, q0, amplitude * (1 - c) * ones)
        dq_d, ddq_d = amplitude * omega * s * ones, amplitude * omega**2 * c * ones
        plant.step(ctrl.step(plant.q, plant.dq, q_d, dq_d, ddq_d, dt), dt)
    return float(np.max(np.abs(pin.difference(model, plant.q, q_d))))


@pytest.mark.slow
@pytest.mark.parametrize("name", [*NAMED, *BY_PATH])
def test_the_default_controller_tracks_on_any_arm(robots, name):
    with np.errstate(all="raise"):  # an overflow on the way is a failure, not a warning
        assert _track(_robot(name, robots)) < 5e-3


@pytest.mark.slow
@pytest.mark.parametrize("name", list(ARMS))
def test_the_default_controller_tracks_on_every_arm_of_the_catalogue(name):
    """Every arm a user may bring (tests/arms.py), loaded as ``run --robot`` loads it."""
    with np.errstate(all="raise"):
        assert _track(load_arm(name)) < 5e-3


def test_the_paper_gains_stay_available_and_differ_from_the_default(robots):
    paper = ai.Gains.paper()
    assert (paper.k_d, paper.lam, paper.k_pi, paper.k_h) == (10.0, 10.0, 1.0, 5e-4)
    assert ai.scenarios.get("paper").gains == paper
    so101 = _robot("so101", robots)
    scaled = ai.Gains.for_robot(so101)
    B = pin.crba(so101.model, so101.model.createData(), so101.reference_posture)
    np.testing.assert_allclose(scaled.k_d, 20.0 * np.diag(B), rtol=1e-12)
    assert np.all(np.asarray(scaled.k_d) * 1e-3 / np.diag(B) < 2.0)  # discrete damping stable


def test_gains_for_a_slow_loop_are_refused(robots):
    with pytest.raises(ai.InvalidArgument, match="control_rate"):
        ai.Gains.for_robot(robots["panda"], control_rate=50.0)


def test_a_link_without_mass_works_in_every_phase(tmp_path):
    """A moving link with no ``<inertial>`` (mass 0) gives no NaN at step 0 in the
    phases that put π̂ into a Pinocchio model (contact, fixed): its inertia is built with
    m = 0 instead of dividing by it."""
    inertial = (
        '<inertial><origin xyz="0.2 0 0"/><mass value="{m}"/><inertia ixx="0.01" iyy="0.01" '
        'izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'
    )
    joint = (
        '<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
        '<origin xyz="{x} 0 0"/><axis xyz="0 1 0"/>'
        '<limit lower="-3" upper="3" effort="50" velocity="3"/></joint>'
    )
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(
        '<robot name="arm"><link name="world"/>'
        f'<link name="l1">{inertial.format(m=1.0)}</link><link name="l2"/>'
        f'<link name="l3">{inertial.format(m=0.5)}</link><link name="tool"/>'
        + joint.format(name="j1", parent="world", child="l1", x=0.0)
        + joint.format(name="j2", parent="l1", child="l2", x=0.4)
        + joint.format(name="j3", parent="l2", child="l3", x=0.2)
        + '<joint name="tip" type="fixed"><parent link="l3"/><child link="tool"/>'
        '<origin xyz="0.4 0 0"/></joint></robot>'
    )
    robot = ai.load_robot(urdf, tip_frame="tool", wrench=("fx", "fz"))
    q, zero = np.array([0.3, -0.5, 0.2]), np.zeros(3)
    for phase in ("free", "identify", "contact", "fixed"):
        ctrl = ai.AdaptiveInteractionController(ai.Regressor(robot), phase=phase)
        assert np.all(np.isfinite(ctrl.step(q, zero, q + 0.01, zero, zero, 1e-3))), phase
