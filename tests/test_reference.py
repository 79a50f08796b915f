"""References: paths, exciting trajectories, IK, the force loop and the contact plane."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import adaptive_interaction as ai
from adaptive_interaction.reference.paths import JointMove, RestToRestTour, TrajectorySequence

# Central differences with step h have truncation error O(h²) ≈ 1e-10 relative for the
# smooth signals below and rounding error O(ε/h) ≈ 1e-10: 1e-7 is a safe bound.
FD_STEP = 1e-5
FD_TOL = 1e-7


def assert_consistent(sample, times):
    for t in times:
        _q, dq, ddq = sample(t)
        q_plus, dq_plus, _ = sample(t + FD_STEP)
        q_minus, dq_minus, _ = sample(t - FD_STEP)
        np.testing.assert_allclose((q_plus - q_minus) / (2 * FD_STEP), dq, atol=FD_TOL)
        np.testing.assert_allclose((dq_plus - dq_minus) / (2 * FD_STEP), ddq, atol=FD_TOL * 10)


def test_linear_path_is_smooth_and_ends_at_rest():
    path = ai.reference.LinearPath((0, 0, 0), (0.2, 0, 0.1), duration=2.0, delay=0.5)
    assert_consistent(path.sample, [0.7, 1.3, 2.2])
    for t in (0.0, 0.5, 2.5, 4.0):
        _, v, a = path.sample(t)
        np.testing.assert_array_equal(v, 0.0)
        np.testing.assert_array_equal(a, 0.0)
    np.testing.assert_allclose(path.sample(3.0)[0], [0.2, 0, 0.1])


def test_exciting_trajectory_derivatives_and_rest_at_ends():
    trajectory = ai.reference.ExcitingTrajectory.random(np.array([0.3, -1.0]), 10.0, seed=2)
    assert_consistent(trajectory.sample, [0.5, 3.3, 7.9])
    for t in (0.0, 10.0):
        q, dq, ddq = trajectory.sample(t)
        np.testing.assert_allclose(q, [0.3, -1.0], atol=1e-15)
        np.testing.assert_allclose(dq, 0.0, atol=1e-12)
        np.testing.assert_allclose(ddq, 0.0, atol=1e-10)


def test_tour_and_sequence_are_continuous():
    a, b, c = np.zeros(2), np.array([0.5, -0.2]), np.array([0.1, 0.4])
    tour = RestToRestTour(np.array([a, b, c]), move_duration=1.0, dwell=0.5)
    assert tour.duration == pytest.approx(0.5 + 2 * 1.5)
    np.testing.assert_allclose(tour.sample(1.6)[0], b)  # dwelling at b
    sequence = TrajectorySequence((tour, JointMove(c, a, 1.0)))
    assert sequence.duration == pytest.approx(tour.duration + 1.0)
    assert_consistent(sequence.sample, [0.9, 2.2, tour.duration + 0.4])
    np.testing.assert_allclose(sequence.sample(sequence.duration)[0], a)


def test_inverse_kinematics_is_exact(paper_robot):
    ik = ai.reference.InverseKinematics(paper_robot)
    target = np.array([0.35, 0.0, -0.3])
    q = ik.solve(np.array([-0.2, -1.8]), target)
    np.testing.assert_allclose(ik.tip_position(q)[[0, 2]], target[[0, 2]], atol=1e-12)


def test_differential_kinematics_matches_the_path(paper_robot):
    """q̇_d, q̈_d of the reference are the time derivatives of the exact IK solution."""
    ik = ai.reference.InverseKinematics(paper_robot)
    path = ai.reference.LinearPath((0.25, 0, -0.3), (0.45, 0, -0.3), duration=3.0)
    guess = np.array([-0.2, -1.8])

    def sample(t):
        x, v, a = path.sample(t)
        return ik.joint_reference(guess, x, v, a, t)

    assert_consistent(sample, [0.6, 1.5, 2.4])


def test_unreachable_target_names_time_and_target(paper_robot):
    ik = ai.reference.InverseKinematics(paper_robot)
    with pytest.raises(ai.errors.UnreachableTarget, match=r"^reference: target .* at t = 1.5000 s"):
        ik.solve(np.array([-0.2, -1.8]), np.array([2.0, 0.0, 0.0]), time=1.5)


def test_force_loop_integrates_and_saturates():
    loop = ai.ForceLoop(normal=(0, 0, -1), desired_force=0.8, gain=0.004, max_shift=0.001)
    h_hat = np.zeros(6)
    shift = loop.update(h_hat, np.zeros(6), 0.1)
    assert shift == pytest.approx(0.004 * 0.8 * 0.1)
    assert loop.shift_rate == pytest.approx(0.0032)
    for _ in range(10):
        loop.update(h_hat, np.zeros(6), 0.1)
    assert loop.shift == pytest.approx(0.001)  # anti-windup bound
    assert loop.shift_rate == 0.0
    pressing = np.array([0, 0, -2.0, 0, 0, 0])  # n·ĥ = 2 N > 0.8 N: back off at once
    assert loop.update(pressing, np.zeros(6), 0.01) < 0.001


def test_contact_plane_is_unilateral():
    plane = ai.simulation.ContactPlane(normal=(0, 0, -2), point=(0, 0, -0.3), stiffness=1000.0)
    np.testing.assert_allclose(plane.normal, [0, 0, -1])
    np.testing.assert_array_equal(plane.wrench(np.array([0.3, 0, -0.29])), 0.0)
    h = plane.wrench(np.array([0.3, 0, -0.301]))
    np.testing.assert_allclose(h, [0, 0, -1.0, 0, 0, 0], atol=1e-9)  # 1 mm · 1000 N/m along n
    with pytest.raises(ai.InvalidArgument, match="^stiffness: "):
        ai.simulation.ContactPlane((0, 0, 1), (0, 0, 0), 0.0)
    with pytest.raises(ai.InvalidArgument, match="^normal: "):
        ai.simulation.ContactPlane((0, 0, 0), (0, 0, 0), 1.0)


@pytest.mark.parametrize("name", ["paper_2dof", "panda", "ur5", "kinova", "xarm7", "z1"])
def test_exciting_trajectory_stays_inside_the_joint_limits(name: str) -> None:
    """The bound ``|w Σ a sin| ≤ Σ a`` holds at every time, so dense samples never come
    within the margin of a limit; and the motion excites (each joint moves)."""
    from adaptive_interaction.reference import exciting_trajectory

    robot = ai.load_robot(name)
    margin = 0.1
    trajectory = exciting_trajectory(robot, duration=20.0, margin=margin, seed=3)
    model = robot.model
    lower, upper = model.lowerPositionLimit, model.upperPositionLimit
    samples = np.array([trajectory.sample(t)[0] for t in np.linspace(0, 20.0, 2001)])
    limited = np.isfinite(lower) & np.isfinite(upper) & (upper - lower < 1e3)
    if robot.nq == robot.nv:
        assert np.all(samples[:, limited] >= lower[limited] + margin - 1e-12)
        assert np.all(samples[:, limited] <= upper[limited] - margin + 1e-12)
        assert np.all(np.ptp(samples, axis=0) > 0.05)
    else:  # continuous joints (cos, sin) are unlimited; the one-coordinate ones are checked
        single = [model.joints[j].idx_q for j in range(1, model.njoints) if model.joints[j].nq == 1]
        rows = [i for i in single if limited[i]]
        assert rows  # Kinova: three limited revolute joints
        assert np.all(samples[:, rows] >= lower[rows] + margin - 1e-12)
        assert np.all(samples[:, rows] <= upper[rows] - margin + 1e-12)


def test_exciting_trajectory_rejects_a_posture_at_a_limit() -> None:
    from adaptive_interaction.reference import exciting_trajectory

    robot = ai.load_robot("panda")
    posture = np.array(robot.model.upperPositionLimit)
    with pytest.raises(ai.InvalidArgument, match="posture"):
        exciting_trajectory(robot, 10.0, posture=posture)


def test_exact_ik_steps_continuous_joints_on_their_circle():
    """The continuous double pendulum (nq = 4, nv = 2): exact position IK reaches a target
    to its tolerance with unit (cos, sin) pairs (nq != nv is not refused)."""
    import warnings

    from adaptive_interaction.robot import example_robot_data_root

    urdf = (
        example_robot_data_root()
        / "example-robot-data/robots/double_pendulum_description/urdf"
        / "double_pendulum_continuous.urdf"
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = ai.load_robot(urdf, tip_offset=(0.0, 0.0, 0.2))
    ik = ai.reference.InverseKinematics(robot, (1, 2))
    q0 = pin.neutral(robot.model)
    target = ik.tip_position(pin.integrate(robot.model, q0, np.array([0.4, -0.9])))
    q = ik.solve(pin.integrate(robot.model, q0, np.array([0.3, -0.7])), target)
    np.testing.assert_allclose(ik.tip_position(q)[1:], target[1:], atol=1e-12)
    np.testing.assert_allclose(q[0::2] ** 2 + q[1::2] ** 2, 1.0, atol=1e-12)


def test_the_shifted_sample_is_the_sample_plus_the_shift_along_the_normal() -> None:
    """``sample_shifted`` (Python floats, the force loop's path) gives exactly
    ``sample(t)[i] + shift[i] n``: the same operations in the same order, over the hold,
    the motion and after it, on a path and normal with three nonzero components."""
    path = ai.reference.LinearPath([0.25, 0.1, -0.3], [0.5, -0.2, -0.31], duration=3.0, delay=1.5)
    normal = np.array([0.3, 0.1, -0.9]) / np.linalg.norm([0.3, 0.1, -0.9])
    rng = np.random.default_rng(0)
    for t in rng.uniform(0.0, 6.0, 500):
        shift = tuple(rng.normal(0.0, 1e-3, 3))
        sample = path.sample(t)
        expected = [part + offset * normal for part, offset in zip(sample, shift, strict=True)]
        for got, want in zip(path.sample_shifted(t, normal, shift), expected, strict=True):
            np.testing.assert_array_equal(got, want)
