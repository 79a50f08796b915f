"""Base (identifiable) parameters ``β = E π``: ``Y_b β = Y π`` on every named robot."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import adaptive_interaction as ai
from adaptive_interaction.dynamics import augmented_regressor, column_energy, information_matrix
from adaptive_interaction.dynamics.base_parameters import BaseParameters, random_configuration

from .conftest import ROBOT_NAMES, random_state, traced_allocation

#: Single steps with gains chosen for the equations, not for the arm's inertia (the
#: warning is for closed loops: tests/test_gain_changes.py).
pytestmark = pytest.mark.filterwarnings("ignore::adaptive_interaction.errors.DivergingDamping")

# Relative tolerance of Y_b β = Y π. The dependencies Y_d = Y_b K hold to rounding (the
# scaled residual is ~1e-15) except on kinova, where the dropped columns carry the
# 2e-13 rad tilt of its URDF's joint axes (1e-13 of the torque scale, see
# BaseParameters.of); 1e-10 leaves three orders of margin there and five elsewhere, and
# a wrong coefficient or a missing base column is an O(1) relative error.
RTOL = 1e-10

# Expected (n_full, n_base): the classical regrouping counts (e.g. 43 inertial base
# parameters of the Panda + 7 viscous frictions; 36 for the 6R arms; the paper arm's 6
# planar inertial combinations + 2 viscous frictions + the rotor inertia of motor 2, that
# of motor 1 folding into link 1's Iyy).
DIMENSIONS = {
    "paper_2dof": (24, 9),
    "panda": (77, 50),
    "ur3": (60, 36),
    "ur5": (60, 36),
    "ur10": (60, 36),
    "kinova": (60, 36),
    "xarm7": (84, 57),
    "z1": (72, 48),
}


@pytest.fixture(scope="module")
def regressors(robots) -> dict[str, tuple[ai.Regressor, ai.Regressor]]:
    """(full, base) regressors per robot; computing the base costs one QR, done once."""
    return {
        name: (ai.Regressor(robots[name]), ai.Regressor(robots[name], base=True)) for name in robots
    }


def relative_error(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def test_registry_is_covered():
    assert set(DIMENSIONS) == set(ROBOT_NAMES)


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_base_dimension_shrinks_p(regressors, name):
    full, base = regressors[name]
    assert (full.n_params, base.n_params) == DIMENSIONS[name]
    assert base.n_full_params == full.n_params
    assert base.full_parameter_names == full.parameter_names
    assert base.base is not None and base.base.n_base == base.n_params
    assert full.base is None and full.full_parameter_names == full.parameter_names


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_base_regressor_reproduces_the_full_torque(robots, regressors, name):
    """Y_b E π = Y π at random states (not the ones used to find the base), for the URDF's
    π, a perturbed one and a random one (every column matters, not only those the URDF
    fills)."""
    robot = robots[name]
    full, base = regressors[name]
    E = base.base.matrix
    rng = np.random.default_rng(17)
    true = full.true_parameters()
    for _ in range(10):
        q, dq, dq_r, ddq_r = random_state(robot, rng)
        Y = full(q, dq, dq_r, ddq_r)
        Y_b = base(q, dq, dq_r, ddq_r)
        np.testing.assert_array_equal(Y_b, Y[:, base.base.indices])
        for theta in (
            true,
            true * rng.uniform(0.5, 1.5, true.size),
            rng.normal(size=true.size),
        ):
            assert relative_error(Y_b @ (E @ theta), Y @ theta) < RTOL
            assert relative_error(Y_b @ base.base.project(theta), Y @ theta) < RTOL


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_base_dimension_is_the_numerical_rank(robots, regressors, name):
    """An independent rank: SVD of the *unscaled* full regressor stacked over twice as many
    states, from another sampler. On every arm here its singular values are >= 4e-2 of the
    largest up to n_base and <= 2e-13 after it, so a 1e-10 threshold sits three orders
    inside the gap on each side. The base columns alone keep that rank."""
    robot = robots[name]
    full, base = regressors[name]
    rng = np.random.default_rng(2024)
    rows = [full(*random_state(robot, rng)) for _ in range(2 * base.base.samples)]
    W = np.vstack(rows)
    sigma_max = np.linalg.norm(W, 2)
    assert np.linalg.matrix_rank(W, tol=1e-10 * sigma_max) == base.n_params
    W_b = W[:, base.base.indices]
    assert np.linalg.matrix_rank(W_b, tol=1e-10 * sigma_max) == base.n_params


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_apply_parameters_makes_rnea_equal_to_base_regressor(robots, regressors, name):
    """The lifted π written into a model: its RNEA (with friction) equals Y_b β, its
    dependent parameters are the URDF's, and it projects back onto β."""
    robot = robots[name]
    full, base = regressors[name]
    rng = np.random.default_rng(5)
    beta_true = base.true_parameters()
    beta = beta_true * rng.uniform(0.7, 1.3, beta_true.size) + 1e-3 * rng.normal(
        size=beta_true.size
    )
    model = robot.model.copy()
    base.apply_parameters(beta, model)
    data = model.createData()
    lifted = full.parameters_of(model)
    dependent = base.base.dependent
    np.testing.assert_allclose(lifted[dependent], full.true_parameters()[dependent], rtol=1e-12)
    np.testing.assert_allclose(base.parameters_of(model), beta, rtol=1e-9, atol=1e-12)
    for _ in range(5):
        q, dq, _, ddq = random_state(robot, rng)
        tau = pin.rnea(model, data, q, dq, ddq) + model.damping * dq
        tau += model.friction * np.tanh(dq / base.coulomb_velocity)  # q̇_r = q̇ here
        assert relative_error(tau, base(q, dq, dq, ddq) @ beta) < RTOL


def test_true_parameters_are_the_projection_of_the_urdf(regressors):
    full, base = regressors["panda"]
    np.testing.assert_array_equal(base.true_parameters(), base.base.project(full.true_parameters()))
    # Applying the true β gives back the URDF model (dependent columns are the URDF's).
    model = base.model.copy()
    base.apply_parameters(base.true_parameters(), model)
    np.testing.assert_allclose(full.parameters_of(model), full.true_parameters(), atol=1e-12)


# ---------------------------------------------------------------------- controller
@pytest.mark.parametrize("name", ["paper_2dof", "panda", "kinova", "xarm7"])
@pytest.mark.parametrize("phase", ["free", "contact"])
def test_controller_torque_matches_the_full_one(robots, regressors, name, phase):
    """Both controllers start from the true parameters. K_π = 1e12 makes one step's
    parameter update dt Yᵀσ / K_π ~1e-12 (negligible at 1e-10), so in phase "free" both hold
    the true parameters while running the regressor path; the wrench adapts by the same law
    in both. Contact runs the RNEA path on the lifted model. Torques agree to rounding."""
    robot = robots[name]
    full, base = regressors[name]
    gains = ai.Gains(k_d=12.0, lam=8.0, k_pi=1e12, k_h=1e-3)
    controllers = [
        ai.AdaptiveInteractionController(reg, gains=gains, phase=phase) for reg in (full, base)
    ]
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, dq, _, _ = random_state(robot, rng)
        q_d = pin.integrate(robot.model, q, 0.05 * rng.normal(size=robot.nv))
        dq_d, ddq_d = rng.normal(size=(2, robot.nv))
        taus = [c.step(q, dq, q_d, dq_d, ddq_d, 1e-3).copy() for c in controllers]
        assert relative_error(taus[1], taus[0]) < RTOL
        np.testing.assert_allclose(
            controllers[1].h_hat, controllers[0].h_hat, rtol=1e-9, atol=1e-12
        )
    np.testing.assert_allclose(
        controllers[1].theta_hat, base.base.project(controllers[0].theta_hat), rtol=1e-9, atol=1e-9
    )


@pytest.mark.parametrize("name", ["paper_2dof", "xarm7"])
def test_controller_adapts_base_parameters_by_law_8(robots, regressors, name):
    """With an ordinary K_π the base controller runs law (8) on β: β̂⁺ = β̂ + dt K_π⁻¹ Y_bᵀ σ,
    u = Y_b β̂⁺ + Jᵀ Sᵀ ĥ⁺ + K_D σ (semi-implicit, as the full controller)."""
    robot = robots[name]
    _, base = regressors[name]
    dt, k_pi, k_h, k_d, lam = 1e-3, 0.5, 1e-3, 10.0, 7.0
    ctrl = ai.AdaptiveInteractionController(
        base, gains=ai.Gains(k_d=k_d, lam=lam, k_pi=k_pi, k_h=k_h), phase="free"
    )
    rng = np.random.default_rng(8)
    q, dq, _, _ = random_state(robot, rng)
    q_d = pin.integrate(robot.model, q, 0.05 * rng.normal(size=robot.nv))
    dq_d, ddq_d = rng.normal(size=(2, robot.nv))
    e = pin.difference(robot.model, q, q_d)
    sigma = dq_d - dq + lam * e
    Y_b = base(q, dq, dq_d + lam * e, ddq_d + lam * (dq_d - dq))
    J = pin.computeFrameJacobian(
        robot.model, robot.model.createData(), q, robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED
    )
    rows = list(ai.dynamics.wrench_indices(ctrl.wrench))
    beta = base.true_parameters() + dt * Y_b.T @ sigma / k_pi
    h = dt * J[rows] @ sigma / k_h
    expected = Y_b @ beta + J[rows].T @ h + k_d * sigma
    tau = ctrl.step(q, dq, q_d, dq_d, ddq_d, dt)
    assert relative_error(tau, expected) < RTOL
    np.testing.assert_allclose(ctrl.theta_hat, beta, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("name", ["panda", "paper_2dof"])  # paper: a partly dependent armature
def test_base_step_allocates_only_in_pinocchio(robots, name):
    """As with the full regressor: the gathers write into preallocated buffers. (NumPy's
    first calls fill internal caches: warm up before tracing; in steady state nothing is
    kept, and the peak is Pinocchio's returned arrays.)"""
    robot = robots[name]
    reg = ai.Regressor(robot, base=True)
    ctrl = ai.AdaptiveInteractionController(reg, phase="free")
    rng = np.random.default_rng(0)
    q, dq, _, _ = random_state(robot, rng)
    q_d, dq_d, ddq_d = q + 0.01, rng.normal(size=robot.nv), rng.normal(size=robot.nv)
    first = ctrl.step(q, dq, q_d, dq_d, ddq_d, 1e-3)
    second = ctrl.step(q, dq, q_d, dq_d, ddq_d, 1e-3)
    binding_bytes = 8 * (2 * robot.nv * reg.n_inertial + 6 * robot.nv)

    def step(_: int) -> None:
        tau = ctrl.step(q, dq, q_d, dq_d, ddq_d, 1e-3)
        assert tau is first or tau is second  # the controller's two torque buffers

    current, peak = traced_allocation(step)  # after ALLOCATION_WARM_UP untraced steps
    assert current < 2048
    assert peak < binding_bytes + 2048


# ---------------------------------------------------------------------- regressor API
@pytest.mark.parametrize("name", ["paper_2dof", "panda", "xarm7"])
def test_every_evaluation_path_speaks_base_coordinates(robots, name):
    robot = robots[name]
    options = {"viscous_friction": True, "armature": True, "coulomb_friction": True}
    full = ai.Regressor(robot, **options)
    base = ai.Regressor(robot, base=True, **options)
    indices = base.base.indices
    rng = np.random.default_rng(4)
    q, dq, dq_r, ddq_r = random_state(robot, rng)
    Y = full(q, dq, dq_r, ddq_r)
    # __call__ with a dirty out buffer, evaluate, the transposed path with a buffer that
    # previous calls wrote, and evaluate_full.
    out = np.full((robot.nv, base.n_params), 7.0)
    np.testing.assert_array_equal(base(q, dq, dq_r, ddq_r, out=out), Y[:, indices])
    buffer = np.zeros((robot.nv, base.n_params))
    base.evaluate(q, dq, dq_r, ddq_r, buffer)
    np.testing.assert_array_equal(buffer, Y[:, indices])
    transposed = np.zeros((base.n_params, robot.nv))
    for _ in range(2):
        q, dq, dq_r, ddq_r = random_state(robot, rng)
        half_sum, half_difference = 0.5 * (dq + dq_r), 0.5 * (dq - dq_r)
        base.evaluate_polarized(
            q, dq, dq_r, ddq_r, half_sum, half_difference, transposed, transposed=True
        )
        np.testing.assert_array_equal(transposed, full(q, dq, dq_r, ddq_r)[:, indices].T)
    Y_full = np.zeros((robot.nv, full.n_params))
    base.evaluate_full(q, dq, dq_r, ddq_r, Y_full)
    np.testing.assert_array_equal(Y_full, full(q, dq, dq_r, ddq_r))
    # Augmented regressor, information matrix and column energy restricted to the base.
    Y_a, Y_a_full = (
        augmented_regressor(base, q, dq, dq_r, ddq_r),
        augmented_regressor(full, q, dq, dq_r, ddq_r),
    )
    np.testing.assert_array_equal(Y_a[:, : base.n_params], Y_a_full[:, indices])
    np.testing.assert_array_equal(Y_a[:, base.n_params :], Y_a_full[:, full.n_params :])
    samples = [(random_state(robot, rng)[0], *rng.normal(size=(2, robot.nv))) for _ in range(4)]
    np.testing.assert_allclose(
        information_matrix(base, samples),
        information_matrix(full, samples)[np.ix_(indices, indices)],
        rtol=1e-13,
    )
    np.testing.assert_allclose(
        column_energy(base, samples), column_energy(full, samples)[indices], rtol=1e-13
    )


def test_base_information_matrix_is_regular_where_the_full_one_is_singular(robots, regressors):
    """What base parameters are for: excitation (eq. 12) can make mean(Y_bᵀ Y_b) positive
    definite; mean(Yᵀ Y) never is (its null space is the dependent directions)."""
    robot = robots["panda"]
    full, base = regressors["panda"]
    rng = np.random.default_rng(6)
    samples = [(random_state(robot, rng)[0], *rng.normal(size=(2, robot.nv))) for _ in range(50)]
    for reg, regular in ((full, False), (base, True)):
        M = information_matrix(reg, samples)
        scale = np.sqrt(np.diag(M))
        scale[scale == 0] = 1.0
        eigenvalues = np.linalg.eigvalsh(M / np.outer(scale, scale))
        assert bool(eigenvalues[0] > 1e-8 * eigenvalues[-1]) is regular


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_names_are_unique_readable_combinations(regressors, name):
    full, base = regressors[name]
    names = base.parameter_names
    assert len(names) == base.n_params == len(set(names))
    for index, label in zip(base.base.indices, names, strict=True):
        assert label and label.split(" ")[0] == full.parameter_names[index]


def test_names_show_the_classical_regrouping(regressors):
    paper = regressors["paper_2dof"][1].parameter_names
    # Link 2's mass at l1 = 0.359 m folds into link 1: m2 l1 into mcx, m2 l1² into Iyy, and
    # rotor 1's inertia into Iyy too (both only ever multiply q̈_1).
    assert "link1.mcx + 0.359 link2.m" in paper
    assert "link1.Iyy + 0.128881 link2.m + joint1.Ia" in paper
    assert "panda_link1.Izz + panda_link2.Iyy" in regressors["panda"][1].parameter_names


# ---------------------------------------------------------------------- BaseParameters API
@pytest.fixture(scope="module")
def panda_base(regressors) -> BaseParameters:
    return regressors["panda"][1].base


def test_maps_are_consistent(panda_base):
    b = panda_base
    E = b.matrix
    assert E.shape == (b.n_base, b.n_full)
    np.testing.assert_array_equal(E[:, b.indices], np.eye(b.n_base))
    np.testing.assert_array_equal(E[:, b.dependent], b.coefficients)
    assert np.all(np.diff(b.indices) > 0) and np.all(np.diff(b.dependent) > 0)
    assert sorted([*b.indices, *b.dependent]) == list(range(b.n_full))
    rng = np.random.default_rng(9)
    theta, beta, reference = (
        rng.normal(size=b.n_full),
        rng.normal(size=b.n_base),
        rng.normal(size=b.n_full),
    )
    np.testing.assert_allclose(b.project(theta), E @ theta, rtol=1e-13, atol=1e-13)
    lifted = b.lift(beta, reference)
    np.testing.assert_allclose(b.project(lifted), beta, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(lifted[b.dependent], reference[b.dependent])
    np.testing.assert_array_equal(b.lift(beta)[b.dependent], 0.0)
    Y = rng.normal(size=(3, 7, b.n_full))
    np.testing.assert_array_equal(b.select(Y), Y[..., b.indices])
    out = np.empty((3, 7, b.n_base))
    assert b.select(Y, out=out) is out
    assert not b.matrix.flags.writeable and not b.indices.flags.writeable
    assert repr(b) == "BaseParameters(n_full=77, n_base=50, tolerance=1e-08, samples=200, seed=0)"
    # A clean rank decision: kept pivots O(1), dropped ones at rounding level.
    assert b.qr_diagonal[b.n_base - 1] > 0.1 and b.qr_diagonal[b.n_base] < 1e-12
    assert b.residual < 1e-12


def test_construction_is_deterministic_and_seed_independent(regressors):
    full, base = regressors["ur5"]
    again = BaseParameters.of(full)
    np.testing.assert_array_equal(again.matrix, base.base.matrix)
    assert again.names == base.parameter_names
    other = BaseParameters.of(full, seed=11, samples=150)
    np.testing.assert_array_equal(other.indices, base.base.indices)
    np.testing.assert_allclose(other.matrix, base.base.matrix, atol=1e-12)


def test_explicit_base_parameters_and_tolerance(robots):
    robot = robots["paper_2dof"]
    full = ai.Regressor(robot)
    chosen = BaseParameters.of(full, tolerance=1e-11, samples=50, seed=3)
    reg = ai.Regressor(robot, base=chosen)
    assert reg.base is chosen and reg.n_params == 9
    # Base parameters of a regressor built from a base one use its full columns.
    np.testing.assert_array_equal(BaseParameters.of(reg, samples=50, seed=3).matrix, chosen.matrix)


def test_random_configuration_respects_limits(robots):
    rng = np.random.default_rng(0)
    for name in ("panda", "kinova"):
        model = robots[name].model
        for _ in range(20):
            q = random_configuration(model, rng)
            for joint in model.joints[1:]:
                rows = slice(joint.idx_q, joint.idx_q + joint.nq)
                if joint.nq == joint.nv:
                    assert np.all(q[rows] >= model.lowerPositionLimit[rows])
                    assert np.all(q[rows] <= model.upperPositionLimit[rows])
                else:  # continuous joint: a unit (cos, sin)
                    assert np.linalg.norm(q[rows]) == pytest.approx(1.0)


@pytest.fixture(scope="module")
def full(paper_robot):
    return ai.Regressor(paper_robot)


class TestBadInput:
    @pytest.mark.parametrize(
        ("kwargs", "argument"),
        [
            ({"samples": 3}, "samples"),
            ({"samples": 20.0}, "samples"),
            ({"samples": True}, "samples"),
            ({"tolerance": 0.0}, "tolerance"),
            ({"tolerance": 1.0}, "tolerance"),
            ({"tolerance": float("nan")}, "tolerance"),
            ({"tolerance": "small"}, "tolerance"),
            ({"seed": -1}, "seed"),
            ({"seed": 1.5}, "seed"),
        ],
    )
    def test_of(self, full, kwargs, argument):
        with pytest.raises(ai.InvalidArgument, match=f"^{argument}: "):
            BaseParameters.of(full, **kwargs)

    def test_of_needs_a_regressor(self, paper_robot):
        with pytest.raises(ai.InvalidArgument, match="^regressor: "):
            BaseParameters.of(paper_robot)

    def test_maps(self, full):
        b = BaseParameters.of(full)
        with pytest.raises(ai.InvalidArgument, match="^parameters: "):
            b.project(np.ones(b.n_base))
        with pytest.raises(ai.NonFiniteValue, match="^parameters: "):
            b.project(np.full(b.n_full, np.nan))
        with pytest.raises(ai.InvalidArgument, match="^base_parameters: "):
            b.lift(np.ones(b.n_full))
        with pytest.raises(ai.InvalidArgument, match="^reference: "):
            b.lift(np.ones(b.n_base), np.ones(3))
        with pytest.raises(ai.InvalidArgument, match="^regressor_matrix: "):
            b.select(np.ones((2, b.n_base)))
        with pytest.raises(ai.InvalidArgument, match="^regressor_matrix: "):
            b.select("not an array")
        with pytest.raises(ai.InvalidArgument, match="^out: "):
            b.select(np.ones((2, b.n_full)), out=np.empty((2, b.n_full)))

    def test_regressor(self, paper_robot, full):
        with pytest.raises(ai.InvalidArgument, match="^base: "):
            ai.Regressor(paper_robot, base="yes")  # type: ignore[arg-type]
        other = BaseParameters.of(ai.Regressor(paper_robot, coulomb_friction=True))
        with pytest.raises(ai.InvalidArgument, match="^base: "):
            ai.Regressor(paper_robot, base=other)
        base = ai.Regressor(paper_robot, base=True)
        with pytest.raises(ai.InvalidArgument, match="^parameters: "):
            base.apply_parameters(full.true_parameters(), paper_robot.model.copy())
        with pytest.raises(ai.InvalidArgument, match="^model: "):
            base.apply_parameters(base.true_parameters(), "model")
        with pytest.raises(ai.InvalidArgument, match="^out: "):
            base(np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2), out=np.zeros((2, 24)))
        with pytest.raises(ai.InvalidArgument, match="^initial_parameters: "):
            ai.AdaptiveInteractionController(base, initial_parameters=full.true_parameters())
