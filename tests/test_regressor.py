"""The Slotine–Li regressor (eq. 2) against Pinocchio's own dynamics, on every named robot."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import adaptive_interaction as ai
from adaptive_interaction.dynamics import augmented_regressor, column_energy
from adaptive_interaction.dynamics.wrench import wrench_indices

from .arms import one_joint_arm
from .conftest import ROBOT_NAMES, random_state

# Relative tolerance of the identity: the two polarised regressor calls and the dense
# crba/Coriolis/gravity evaluation differ only by floating-point rounding, ~1e-15 relative
# per operation over a few hundred operations; 1e-10 leaves five orders of margin and
# still catches any wrong coefficient (a single-term error is O(1) relative).
RTOL = 1e-10


def reference_torque(robot, q, dq, dq_r, ddq_r, coulomb_velocity=0.01):
    """B q̈_r + C(q, q̇) q̇_r + g + F q̇_r + F_c tanh(q̇_r/v) from Pinocchio's dense terms."""
    model = robot.model
    data = model.createData()
    B = pin.crba(model, data, q)
    B = np.triu(B) + np.triu(B, 1).T
    C = pin.computeCoriolisMatrix(model, data, q, dq)
    g = pin.computeGeneralizedGravity(model, data, q)
    return (
        B @ ddq_r
        + C @ dq_r
        + g
        + model.damping * dq_r
        + model.friction * np.tanh(dq_r / coulomb_velocity)
    )


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_slotine_li_identity(robots, name):
    robot = robots[name]
    regressor = ai.Regressor(robot)
    theta = regressor.true_parameters()
    rng = np.random.default_rng(7)
    for _ in range(10):
        q, dq, dq_r, ddq_r = random_state(robot, rng)
        Y = regressor(q, dq, dq_r, ddq_r)
        expected = reference_torque(robot, q, dq, dq_r, ddq_r)
        scale = max(1.0, float(np.max(np.abs(expected))))
        np.testing.assert_allclose(Y @ theta, expected, rtol=0, atol=RTOL * scale)


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_equals_rnea_when_reference_is_the_motion(robots, name):
    robot = robots[name]
    regressor = ai.Regressor(robot)
    model, data = robot.model, robot.model.createData()
    rng = np.random.default_rng(3)
    q, dq, _, ddq = random_state(robot, rng)
    expected = pin.rnea(model, data, q, dq, ddq) + model.damping * dq
    expected += model.friction * np.tanh(dq / regressor.coulomb_velocity)  # q̇_r = q̇ here
    Y = regressor(q, dq, dq, ddq)
    scale = max(1.0, float(np.max(np.abs(expected))))
    np.testing.assert_allclose(Y @ regressor.true_parameters(), expected, atol=RTOL * scale)


def test_parameter_layout_of_paper_arm(paper_robot):
    regressor = ai.Regressor(paper_robot)
    # 2 bodies × 10 inertial parameters, viscous friction and armature (both in the URDF/SRDF).
    assert regressor.n_params == 24
    assert regressor.parameter_names[:2] == ("link1.m", "link1.mcx")
    assert regressor.parameter_names[20:] == ("joint1.fv", "joint2.fv", "joint1.Ia", "joint2.Ia")
    theta = regressor.true_parameters()
    # Link 1 carries motor 2 (14 kg) at the elbow, merged by the URDF parser.
    assert theta[0] == pytest.approx(9.78 + 14.0)
    np.testing.assert_allclose(theta[20:], [0.5, 0.5, 0.267, 0.267])


def test_optional_columns_can_be_switched(paper_robot):
    bare = ai.Regressor(paper_robot, viscous_friction=False, armature=False)
    full = ai.Regressor(paper_robot, coulomb_friction=True)
    assert bare.n_params == 20
    assert full.n_params == 26
    assert full.parameter_names[-1] == "joint2.fc"


def test_apply_parameters_makes_rnea_equal_to_regressor(robots):
    robot = robots["xarm7"]  # viscous and Coulomb friction from the URDF
    regressor = ai.Regressor(robot)
    rng = np.random.default_rng(5)
    theta = regressor.true_parameters() * rng.uniform(0.5, 1.5, regressor.n_params)
    model = robot.model.copy()
    regressor.apply_parameters(theta, model)
    q, dq, _, ddq = random_state(robot, rng)
    tau = pin.rnea(model, model.createData(), q, dq, ddq) + model.damping * dq
    tau += model.friction * np.tanh(dq / regressor.coulomb_velocity)  # q̇_r = q̇ here
    np.testing.assert_allclose(regressor(q, dq, dq, ddq) @ theta, tau, atol=1e-9)


@pytest.mark.parametrize("name", ["paper_2dof", "panda", "ur5"])
def test_augmented_regressor_adds_jacobian_transpose_columns(robots, name):
    robot = robots[name]
    regressor = ai.Regressor(robot)
    rng = np.random.default_rng(11)
    q, dq, dq_r, ddq_r = random_state(robot, rng)
    wrench = rng.normal(size=6)
    components = robot.wrench
    Y_a = augmented_regressor(regressor, q, dq, dq_r, ddq_r)
    assert Y_a.shape == (robot.nv, regressor.n_params + len(components))
    J = pin.computeFrameJacobian(
        robot.model, robot.model.createData(), q, robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED
    )
    S_h = wrench[list(wrench_indices(components))]
    expected = (
        regressor(q, dq, dq_r, ddq_r) @ regressor.true_parameters()
        + J[list(wrench_indices(components))].T @ S_h
    )
    np.testing.assert_allclose(Y_a @ np.concatenate([regressor.true_parameters(), S_h]), expected)


def test_augmented_regressor_takes_the_given_wrench_and_names_a_bad_q(robots):
    """``wrench`` selects the columns ``Jᵀ Sᵀ`` (not the robot's default): with ``("mz",
    "fx")`` the last two columns are the ``mz`` and ``fx`` rows of the tip Jacobian, in that
    order; the regressor's columns are unchanged. A ``q`` of the wrong length is refused
    as ``q``."""
    robot = robots["panda"]
    regressor = ai.Regressor(robot)
    q, dq, dq_r, ddq_r = random_state(robot, np.random.default_rng(12))
    Y_a = augmented_regressor(regressor, q, dq, dq_r, ddq_r, wrench=("mz", "fx"))
    assert Y_a.shape == (robot.nv, regressor.n_params + 2)
    J = pin.computeFrameJacobian(
        robot.model, robot.model.createData(), q, robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED
    )
    np.testing.assert_array_equal(Y_a[:, regressor.n_params :], J[[5, 0]].T)
    np.testing.assert_array_equal(Y_a[:, : regressor.n_params], regressor(q, dq, dq_r, ddq_r))
    with pytest.raises(ai.InvalidArgument, match="^q: "):
        augmented_regressor(regressor, q[:-1], dq, dq_r, ddq_r)


def test_column_energy_is_mean_square(paper_robot):
    regressor = ai.Regressor(paper_robot)
    rng = np.random.default_rng(0)
    samples = [tuple(rng.normal(size=(3, 2))) for _ in range(5)]
    energy = column_energy(regressor, samples)
    expected = np.mean([regressor(q, v, v, a) ** 2 for q, v, a in samples], axis=0).sum(axis=0)
    np.testing.assert_allclose(energy, expected)


@pytest.mark.parametrize("name", ["paper_2dof", "panda", "kinova", "xarm7"])
def test_identity_with_random_physical_parameters(robots, name):
    """Every column counts: random bodies (all ten inertial parameters non-zero), random
    friction and armature, written into a model copy with apply_parameters, must give the
    same torque by the regressor as by that model's dense dynamics."""
    robot = robots[name]
    regressor = ai.Regressor(robot, viscous_friction=True, armature=True, coulomb_friction=True)
    rng = np.random.default_rng(21)
    pin.seed(5)
    theta = np.concatenate(
        [pin.Inertia.Random().toDynamicParameters() for _ in range(robot.model.njoints - 1)]
        + [rng.uniform(0.1, 2.0, robot.nv) for _ in range(3)]
    )
    model = robot.model.copy()
    regressor.apply_parameters(theta, model)
    other = ai.Robot(robot.name, model, robot.tip_frame, robot.tip_frame_id)
    for _ in range(5):
        q, dq, dq_r, ddq_r = random_state(robot, rng)
        expected = reference_torque(other, q, dq, dq_r, ddq_r)
        scale = max(1.0, float(np.max(np.abs(expected))))
        Y = regressor(q, dq, dq_r, ddq_r)
        np.testing.assert_allclose(Y @ theta, expected, atol=RTOL * scale)


@pytest.mark.parametrize("name", ["paper_2dof", "panda", "xarm7"])
def test_public_call_equals_the_unchecked_evaluation_exactly(robots, name):
    """The checked call's fast path (the halves from one product of the stacked inputs) and
    its fallback (lists, the full checks) give the unchecked evaluation's Y bit for bit."""
    robot = robots[name]
    regressor = ai.Regressor(robot)
    rng = np.random.default_rng(3)
    for scale in (1e-3, 1.0, 1e3):
        q, dq, dq_r, ddq_r = random_state(robot, rng)
        dq, dq_r, ddq_r = scale * dq, scale * dq_r, scale * ddq_r
        expected = np.zeros((robot.nv, regressor.n_params))
        regressor.evaluate(q, dq, dq_r, ddq_r, expected)
        np.testing.assert_array_equal(regressor(q, dq, dq_r, ddq_r), expected)
        lists = [list(v) for v in (q, dq, dq_r, ddq_r)]
        np.testing.assert_array_equal(regressor(*lists), expected)


def test_out_argument_is_checked_and_overwritten(paper_robot):
    regressor = ai.Regressor(paper_robot)
    args = (np.array([0.3, -1.0]), np.ones(2), np.full(2, 0.5), np.ones(2))
    out = np.ones((2, regressor.n_params))
    np.testing.assert_array_equal(regressor(*args, out=out), regressor(*args))
    with pytest.raises(ai.InvalidArgument, match="^out: "):
        regressor(*args, out=np.ones((regressor.n_params, 2)).T)
    with pytest.raises(ai.InvalidArgument, match="^q: "):
        regressor([0.1, 0.2, 0.3], *args[1:])


def test_coulomb_velocity_per_joint(robots):
    """``v_c`` may be one per DOF: each Coulomb column is ``tanh(q̇_r,j / v_c,j)``; a wrong
    shape or a non-positive entry is refused naming the argument."""
    robot = robots["xarm7"]
    scales = np.linspace(0.002, 0.2, robot.nv)
    regressor = ai.Regressor(robot, coulomb_velocity=scales)
    rng = np.random.default_rng(11)
    q, dq, dq_r, ddq_r = random_state(robot, rng)
    expected = reference_torque(robot, q, dq, dq_r, ddq_r, coulomb_velocity=scales)
    torque = regressor(q, dq, dq_r, ddq_r) @ regressor.true_parameters()
    np.testing.assert_allclose(
        torque, expected, rtol=0, atol=RTOL * max(1.0, np.abs(expected).max())
    )
    with pytest.raises(ai.InvalidArgument, match=r"coulomb_velocity.*shape \(7,\)"):
        ai.Regressor(robot, coulomb_velocity=np.ones(3))
    with pytest.raises(ai.InvalidArgument, match="coulomb_velocity.*strictly positive"):
        ai.Regressor(robot, coulomb_velocity=np.r_[np.ones(6), 0.0])


def test_a_one_joint_arm_is_refused_by_name(tmp_path):
    """Pinocchio returns a 1-DOF model's regressor as a vector: refused up front, naming the
    argument (not inside NumPy with a broadcasting error)."""
    robot = one_joint_arm(tmp_path)
    with pytest.raises(
        ai.InvalidArgument, match=r"^robot: .*at least 2 degrees of freedom.*nv = 1"
    ):
        ai.Regressor(robot)


def test_the_coulomb_scale_is_fixed_when_made() -> None:
    """The regressor's and the observer's Coulomb columns are scaled by ``coulomb_velocity``
    when they are made; reassigning it is refused, not accepted and ignored (the columns
    would stay at 0.462 where a regressor made with 0.1 gives 0.0500)."""
    robot = ai.load_robot("paper_2dof")
    regressor = ai.Regressor(robot, coulomb_friction=True)
    observer = ai.estimation.MomentumObserver(robot, gain=50.0)
    for part in (regressor, observer):
        with pytest.raises(AttributeError, match="coulomb_velocity is fixed"):
            part.coulomb_velocity = 0.1  # type: ignore[misc]
        assert part.coulomb_velocity == 0.01
