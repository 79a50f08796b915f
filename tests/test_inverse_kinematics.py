"""The exact position IK (Newton): its arguments, 1 to 3 axes, continuous joints, and where it
refuses (a singular Jacobian, a target Newton cannot reach)."""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

import adaptive_interaction as ai
from adaptive_interaction.robot import example_robot_data_root

from .arms import load, one_joint_arm

# Newton stops at 1e-13 m; the checks below leave a factor of 10 for rounding of the tip's
# forward kinematics (a few products of lengths below a metre).
REACHED = 1e-12
# Central differences with step 1e-6 s: truncation ~1e-12 relative, rounding ~1e-16/1e-6.
FD_STEP, FD_TOL = 1e-6, 1e-6


@pytest.mark.parametrize(
    ("axes", "message"),
    [
        ((0.0, 2.0), "integer position axes"),
        ((0,), "2 distinct position axes"),
        ((0, 0), "2 distinct"),
    ],
)
def test_axes_are_checked(paper_robot, axes, message):
    with pytest.raises(ai.InvalidArgument, match=rf"^axes: expected .*{message}"):
        ai.reference.InverseKinematics(paper_robot, axes)


@pytest.mark.parametrize("value", [0, 1.5, True])
def test_max_iterations_is_a_positive_integer(paper_robot, value):
    with pytest.raises(ai.InvalidArgument, match="^max_iterations: expected an integer >= 1"):
        ai.reference.InverseKinematics(paper_robot, max_iterations=value)


def test_a_one_joint_arm_is_refused(tmp_path):
    with pytest.raises(ai.InvalidArgument, match="^robot: expected an arm with at least 2"):
        ai.reference.InverseKinematics(one_joint_arm(tmp_path), (1,))


def test_three_axes():
    """The three-joint finger_edu on x, y, z (the 3×3 inverse): Newton reaches the target,
    and q̇_d, q̈_d are the time derivatives of the solution along a path."""
    robot, axes = load("finger-edu"), (0, 1, 2)
    ik = ai.reference.InverseKinematics(robot, axes)
    q0 = robot.reference_posture + 0.2
    start = ik.tip_position(q0)
    goal = ik.tip_position(q0 + 0.1)
    q = ik.solve(q0, goal)
    np.testing.assert_allclose(ik.tip_position(q), goal, atol=REACHED)
    path = ai.reference.LinearPath(start, goal, duration=1.0)

    def sample(t):
        return ik.joint_reference(q0, *path.sample(t), t)

    for t in (0.3, 0.6):
        _, dq, ddq = sample(t)
        q_plus, dq_plus, _ = sample(t + FD_STEP)
        q_minus, dq_minus, _ = sample(t - FD_STEP)
        np.testing.assert_allclose((q_plus - q_minus) / (2 * FD_STEP), dq, atol=FD_TOL)
        np.testing.assert_allclose((dq_plus - dq_minus) / (2 * FD_STEP), ddq, atol=FD_TOL)


def test_continuous_joints_track_on_their_circle():
    """Continuous joints (nq = 4 for 2 joints): the tracker extrapolates and steps on the
    circle (pin.integrate); every sample reaches its target and stays a unit (cos, sin)."""
    root = example_robot_data_root()
    assert root is not None
    urdf = root / "example-robot-data/robots/double_pendulum_description/urdf"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = ai.load_robot(urdf / "double_pendulum_continuous.urdf", tip_offset=(0, 0, 0.2))
    ik = ai.reference.InverseKinematics(robot, (1, 2))
    q0 = pin.integrate(robot.model, pin.neutral(robot.model), np.array([0.4, -0.9]))
    ik.reset(q0)
    center = ik.tip_position(q0)
    for k in range(300):
        t = 0.001 * k
        x = center + 0.005 * np.array([0.0, np.sin(t), 1.0 - np.cos(t)])
        v = 0.005 * np.array([0.0, np.cos(t), np.sin(t)])
        a = 0.005 * np.array([0.0, -np.sin(t), np.cos(t)])
        q, _, _ = ik.track(x, v, a, 0.001, t)
        np.testing.assert_allclose(ik.tip_position(q)[1:], x[1:], atol=REACHED)
        np.testing.assert_allclose(q[0::2] ** 2 + q[1::2] ** 2, 1.0, atol=1e-12)


def test_a_singular_jacobian_is_refused(paper_robot):
    """The paper arm stretched (q₂ = 0): its task Jacobian is singular."""
    ik = ai.reference.InverseKinematics(paper_robot)
    with pytest.raises(ai.errors.UnreachableTarget, match=r"2\.5000 s .*kinematic singularity"):
        ik.differential(np.array([0.3, 0.0]), np.zeros(3), np.zeros(3), time=2.5)


def test_newton_that_does_not_converge_says_so(paper_robot):
    """One iteration from far away leaves a residual of centimetres: refused, not returned."""
    ik = ai.reference.InverseKinematics(paper_robot, max_iterations=1)
    target = ai.reference.InverseKinematics(paper_robot).tip_position(np.array([1.0, 1.0]))
    with pytest.raises(ai.errors.UnreachableTarget, match="Newton did not converge"):
        ik.solve(np.array([-0.5, -1.5]), target)
