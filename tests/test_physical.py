"""Physical consistency (Wensing et al. 2017) and the log-Cholesky map (Rucker & Wensing 2022)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import adaptive_interaction as ai
from adaptive_interaction.dynamics.log_cholesky import LogCholeskyMap
from adaptive_interaction.dynamics.physical import (
    NonPhysicalParameters,
    is_physical,
    nonnegative_indices,
    physical_margin,
    physical_violations,
    pseudo_inertia,
)

from .conftest import ROBOT_NAMES

EPS = np.finfo(float).eps

# Round trip π → θ → π: Cholesky is backward stable, U Uᵀ = J + δJ with |δJ| ≲ 4 n ε |J|
# (n = 4) whatever the conditioning of J, and π is linear in J; 1e-10 relative to the
# body's largest entry leaves four orders of margin over the ~1e-15 that is observed.
ROUND_TRIP_RTOL = 1e-10

# Bounds of random log-Cholesky coordinates: α ∈ [-3, 3] is a mass e^{2α} from 2.5 g to
# 400 kg; t ∈ [-1, 1] m a centre of mass within a metre of the joint; e^{d} ∈ [0.05, 2.7] m
# and s ∈ [-1, 1] m the spread of the mass about it. Over this box the smallest relative
# eigenvalue of J stays above 1e-9 (sampled), far above the ~1e-16 rounding of its entries,
# so "always physical" is a statement about the map and not about rounding luck.
ALPHA = st.floats(-3.0, 3.0, allow_nan=False)
LOG_DIAGONAL = st.floats(-3.0, 1.0, allow_nan=False)
OFF_DIAGONAL = st.floats(-1.0, 1.0, allow_nan=False)
BODY_COORDINATES = st.tuples(ALPHA, *([LOG_DIAGONAL] * 3), *([OFF_DIAGONAL] * 6)).map(np.array)


@pytest.fixture(scope="module")
def panda_map(robots) -> LogCholeskyMap:
    regressor = ai.Regressor(
        robots["panda"], viscous_friction=True, armature=True, coulomb_friction=True
    )
    return LogCholeskyMap(regressor)


def random_coordinates(mapping: LogCholeskyMap, seed: int) -> np.ndarray:
    """Coordinates inside the bounds above, friction/armature coordinates in [-3, 1]."""
    rng = np.random.default_rng(seed)
    theta = rng.uniform(-1.0, 1.0, mapping.n_params)
    blocks = theta[: 10 * mapping.n_bodies].reshape(-1, 10)
    blocks[:, 0] = rng.uniform(-3.0, 3.0, mapping.n_bodies)
    blocks[:, 1:4] = rng.uniform(-3.0, 1.0, (mapping.n_bodies, 3))
    theta[10 * mapping.n_bodies :] = rng.uniform(-3.0, 1.0, mapping.n_params - blocks.size)
    return theta


# ---------------------------------------------------------------------------- validity
def test_pseudo_inertia_is_the_second_moment_of_point_masses():
    """J = Σ m_i [x_i; 1][x_i; 1]ᵀ for a body made of point masses (the definition)."""
    rng = np.random.default_rng(0)
    masses = rng.uniform(0.1, 2.0, 5)
    points = rng.normal(scale=0.3, size=(5, 3))
    inertia = sum(
        m * (x @ x * np.eye(3) - np.outer(x, x)) for m, x in zip(masses, points, strict=True)
    )
    block = np.array(
        [
            masses.sum(),
            *(masses @ points),
            inertia[0, 0],
            inertia[0, 1],
            inertia[1, 1],
            inertia[0, 2],
            inertia[1, 2],
            inertia[2, 2],
        ]
    )
    expected = sum(m * np.outer([*x, 1.0], [*x, 1.0]) for m, x in zip(masses, points, strict=True))
    # Sums of five products of O(1) numbers: rounding ~1e-15.
    np.testing.assert_allclose(pseudo_inertia(block), expected, rtol=0, atol=1e-13)
    # Five points in general position span R⁴: J ≻ 0.
    assert is_physical(block)


def test_pseudo_inertia_matches_pinocchio():
    pin.seed(3)
    for _ in range(20):
        block = pin.Inertia.Random().toDynamicParameters()
        expected = pin.PseudoInertia.FromDynamicParameters(block).toMatrix()
        np.testing.assert_allclose(pseudo_inertia(block), expected, rtol=0, atol=1e-14)


def test_degenerate_bodies_are_not_strictly_physical():
    # A point mass at c has J = m [c; 1][c; 1]ᵀ, of rank one.
    point = pin.Inertia(2.0, np.array([0.1, 0.2, 0.3]), np.zeros((3, 3))).toDynamicParameters()
    assert not is_physical(point)
    box = pin.Inertia.FromBox(1.0, 0.1, 0.2, 0.3).toDynamicParameters()
    assert is_physical(box)
    # The smallest eigenvalue of a 0.1 × 0.2 × 0.3 m, 1 kg box's J is m (0.1)²/12 ≈ 8.3e-4.
    assert is_physical(box, tolerance=8e-4)
    assert not is_physical(box, tolerance=9e-4)


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_urdf_parameters_are_physical_and_round_trip(robots, name):
    regressor = ai.Regressor(robots[name])
    pi = regressor.true_parameters()
    assert physical_violations(regressor, pi) == []
    assert np.all(physical_margin(regressor, pi) > 0.0)
    assert all(is_physical(pi[10 * b : 10 * b + 10]) for b in range(regressor.n_inertial // 10))
    mapping = LogCholeskyMap(regressor)
    theta = mapping.to_coordinates(pi)
    back = mapping.to_parameters(theta)
    for start in range(0, regressor.n_params, 10):
        block = slice(start, min(start + 10, regressor.n_params))
        scale = np.max(np.abs(pi[block]))
        np.testing.assert_allclose(back[block], pi[block], rtol=0, atol=ROUND_TRIP_RTOL * scale)


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_clip_map_round_trips_zero_friction_and_armature(robots, name):
    # Every optional column on: most URDFs have zero damping/armature/friction somewhere.
    regressor = ai.Regressor(
        robots[name], viscous_friction=True, armature=True, coulomb_friction=True
    )
    pi = regressor.true_parameters()
    mapping = LogCholeskyMap(regressor, nonnegative="clip")
    back = mapping.to_parameters(mapping.to_coordinates(pi))
    scale = np.max(np.abs(pi))
    np.testing.assert_allclose(back, pi, rtol=0, atol=ROUND_TRIP_RTOL * scale)
    if np.any(pi[nonnegative_indices(regressor)] == 0.0):
        with pytest.raises(NonPhysicalParameters, match=r"nonnegative='clip'"):
            LogCholeskyMap(regressor).to_coordinates(pi)


def test_negative_mass_is_named(robots):
    regressor = ai.Regressor(robots["panda"])
    pi = regressor.true_parameters()
    pi[20:30] *= -1.0  # third body: every entry flipped, m < 0
    body = regressor.parameter_names[20].rsplit(".", 1)[0]
    violations = physical_violations(regressor, pi)
    assert len(violations) == 1
    assert violations[0].startswith(f"{body}: mass -")
    margins = physical_margin(regressor, pi)
    assert margins[2] < 0 and np.all(np.delete(margins, 2) > 0)
    with pytest.raises(NonPhysicalParameters) as error:
        LogCholeskyMap(regressor).to_coordinates(pi)
    assert error.value.argument == "parameters"
    assert body in str(error.value) and error.value.violations == tuple(violations)
    assert isinstance(error.value, ai.InvalidArgument) and isinstance(error.value, ValueError)


def test_triangle_inequality_violation_is_named(robots):
    regressor = ai.Regressor(robots["ur5"])
    pi = regressor.true_parameters()
    # Body 1 (index 0): a 1 kg body at the origin with principal moments (1, 1, 3) kg m²:
    # positive, yet 1 + 1 < 3, which no mass distribution achieves.
    pi[0:10] = [1.0, 0, 0, 0, 1.0, 0, 1.0, 0, 0, 3.0]
    body = regressor.parameter_names[0].rsplit(".", 1)[0]
    violations = physical_violations(regressor, pi)
    assert len(violations) == 1 and violations[0].startswith(f"{body}: pseudo-inertia")
    assert "I1 + I2 > I3" in violations[0]
    # J's moment block is ½ tr(Ī) − Ī = diag(1.5, 1.5, −0.5): smallest eigenvalue −0.5.
    np.testing.assert_allclose(physical_margin(regressor, pi)[0], -0.5, rtol=1e-12)
    with pytest.raises(NonPhysicalParameters, match=body):
        LogCholeskyMap(regressor).to_coordinates(pi)


def test_negative_friction_is_named(robots):
    regressor = ai.Regressor(robots["xarm7"])
    pi = regressor.true_parameters()
    index = regressor.n_params - 1  # the last Coulomb coefficient
    pi[index] = -0.5
    assert physical_violations(regressor, pi) == [f"{regressor.parameter_names[index]} = -0.5 < 0"]
    for mode in ("log", "clip"):
        with pytest.raises(NonPhysicalParameters, match=r"\.fc = -0\.5 < 0"):
            LogCholeskyMap(regressor, nonnegative=mode).to_coordinates(pi)


# ---------------------------------------------------------------------- the map
@settings(max_examples=200, deadline=None)
@given(body=BODY_COORDINATES)
def test_every_coordinate_gives_a_physical_body_and_round_trips(body):
    regressor = ai.Regressor(ai.load_robot("paper_2dof"))
    mapping = LogCholeskyMap(regressor)
    theta = np.concatenate([body, body[::-1], np.zeros(regressor.n_params - 20)])
    pi = mapping.to_parameters(theta)
    assert physical_violations(regressor, pi) == []
    # Agrees with Pinocchio's own map (same formulas, different summation order).
    expected = pin.LogCholeskyParameters(body).toDynamicParameters()
    np.testing.assert_allclose(pi[:10], expected, rtol=0, atol=1e-13 * np.max(np.abs(expected)))
    # θ → π → θ: the Cholesky factor of J + δJ moves by ~cond(J) ε relative (its forward
    # error), so the recovered coordinates carry the same error, with a factor 100 of margin.
    J = pseudo_inertia(pi[:10])
    eigenvalues = np.linalg.eigvalsh(J)
    condition = eigenvalues[-1] / eigenvalues[0]
    back = mapping.to_coordinates(pi)
    np.testing.assert_allclose(back[:10], body, rtol=0, atol=100 * EPS * condition)


@settings(max_examples=50, deadline=None)
@given(theta=arrays(np.float64, 91, elements=st.floats(-3.0, 1.0, allow_nan=False)))
def test_random_coordinates_of_a_full_vector_are_physical(panda_map, theta):
    pi = panda_map.to_parameters(theta)
    assert physical_violations(panda_map.regressor, pi) == []
    assert np.all(pi[nonnegative_indices(panda_map.regressor)] > 0.0)


def test_jacobian_matches_central_differences(panda_map):
    theta = random_coordinates(panda_map, seed=1)
    J = panda_map.jacobian(theta)
    step = 1e-6
    numeric = np.empty_like(J)
    for j in range(panda_map.n_params):
        e = np.zeros(panda_map.n_params)
        e[j] = step
        numeric[:, j] = (
            panda_map.to_parameters(theta + e) - panda_map.to_parameters(theta - e)
        ) / (2 * step)
    # Central differences: truncation h² |π'''| / 6 ~ 1e-12 |π| and rounding ε |π| / h ~ 2e-10
    # |π| (π'' and π''' are of the order of π for these exponential/quadratic maps).
    scale = max(1.0, float(np.max(np.abs(panda_map.to_parameters(theta)))))
    np.testing.assert_allclose(J, numeric, rtol=0, atol=1e-8 * scale)
    # Block diagonal: nothing couples two bodies or a body and a friction entry.
    mask = np.zeros_like(J, dtype=bool)
    for b in range(panda_map.n_bodies):
        mask[10 * b : 10 * b + 10, 10 * b : 10 * b + 10] = True
    mask[np.diag_indices(panda_map.n_params)] = True
    assert np.all(J[~mask] == 0.0)


def test_pullback_and_combined_step_match_the_jacobian(panda_map):
    rng = np.random.default_rng(5)
    for seed in range(5):
        theta = random_coordinates(panda_map, seed)
        gradient = rng.normal(size=panda_map.n_params)
        J = panda_map.jacobian(theta)
        expected = J.T @ gradient
        # Different summation orders of the same ~30-term sums: 1e-12 relative to |J||g|.
        atol = 1e-12 * float(np.max(np.abs(J))) * float(np.max(np.abs(gradient))) * 10
        np.testing.assert_allclose(panda_map.pullback(theta, gradient), expected, rtol=0, atol=atol)
        pi, pulled = np.empty(panda_map.n_params), np.empty(panda_map.n_params)
        panda_map.write_step(theta, gradient, pi, pulled)
        # The combined step sums the same products in another (BLAS) order: a few ulps.
        np.testing.assert_allclose(
            pi, panda_map.to_parameters(theta), rtol=0, atol=16 * EPS * np.max(np.abs(pi))
        )
        np.testing.assert_allclose(pulled, expected, rtol=0, atol=atol)
        blocks, diagonal = panda_map.jacobian_blocks(theta)
        np.testing.assert_array_equal(blocks[2], J[20:30, 20:30])
        np.testing.assert_array_equal(diagonal, np.diag(J)[70:])
        # The control step's pullback, given π(θ) (and the exponentials of that evaluation).
        for loaded in (False, True):
            given = np.empty(panda_map.n_params)
            panda_map.write_parameters(theta, pi)
            panda_map.write_pullback(theta, gradient, given, pi, loaded)
            np.testing.assert_allclose(given, expected, rtol=0, atol=atol)


def test_clip_mode(robots):
    regressor = ai.Regressor(robots["panda"], armature=True)
    mapping = LogCholeskyMap(regressor, nonnegative="clip")
    theta = random_coordinates(mapping, seed=2)
    theta[70:] = np.linspace(-1.0, 1.0, 14)
    pi = mapping.to_parameters(theta)
    np.testing.assert_array_equal(pi[70:], np.maximum(theta[70:], 0.0))
    # The Jacobian of the clipped entries is the identity of the feasible set θ >= 0.
    np.testing.assert_array_equal(np.diag(mapping.jacobian(theta))[70:], 1.0)
    gradient = np.ones(mapping.n_params)
    np.testing.assert_array_equal(mapping.pullback(theta, gradient)[70:], 1.0)
    assert mapping.project(theta) is theta
    assert np.all(theta[70:] >= 0.0) and theta[70] == 0.0 and theta[-1] == 1.0
    log_theta = theta.copy()
    LogCholeskyMap(regressor).project(log_theta)  # nothing to project in log coordinates
    np.testing.assert_array_equal(log_theta, theta)


def test_out_arrays_are_written(panda_map):
    theta = random_coordinates(panda_map, seed=3)
    out = np.empty(panda_map.n_params)
    assert panda_map.to_parameters(theta, out=out) is out
    coordinates = np.empty(panda_map.n_params)
    assert panda_map.to_coordinates(out, out=coordinates) is coordinates
    np.testing.assert_allclose(coordinates, theta, rtol=ROUND_TRIP_RTOL, atol=1e-12)
    jac = np.empty((panda_map.n_params, panda_map.n_params))
    assert panda_map.jacobian(theta, out=jac) is jac
    grad = np.empty(panda_map.n_params)
    assert panda_map.pullback(theta, np.ones(panda_map.n_params), out=grad) is grad


# ---------------------------------------------------------------------- bad input
def test_bad_input_raises_typed_errors(panda_map, robots):
    n = panda_map.n_params
    regressor = panda_map.regressor
    cases = [
        ("block", lambda: pseudo_inertia(np.zeros(9))),
        ("block", lambda: is_physical("not a vector")),
        ("tolerance", lambda: is_physical(np.ones(10), tolerance=-1.0)),
        ("regressor", lambda: LogCholeskyMap(robots["panda"])),
        ("regressor", lambda: physical_margin(None, np.zeros(n))),
        ("nonnegative", lambda: LogCholeskyMap(regressor, nonnegative="exp")),
        ("parameters", lambda: physical_violations(regressor, np.zeros(n - 1))),
        ("parameters", lambda: panda_map.to_coordinates(np.zeros((n, 1)))),
        ("coordinates", lambda: panda_map.to_parameters(np.zeros(n + 1))),
        ("coordinates", lambda: panda_map.jacobian(np.zeros(3))),
        ("coordinates", lambda: panda_map.project(np.zeros(n, dtype=np.float32))),
        ("gradient", lambda: panda_map.pullback(np.zeros(n), np.zeros(2))),
        ("out", lambda: panda_map.to_parameters(np.zeros(n), out=np.zeros(n + 1))),
        ("out", lambda: panda_map.pullback(np.zeros(n), np.zeros(n), out=np.zeros((n, 1)))),
        ("out", lambda: panda_map.jacobian(np.zeros(n), out=np.zeros((n, n)).T[:, ::2])),
    ]
    for argument, call in cases:
        with pytest.raises(ai.InvalidArgument) as error:
            call()
        assert error.value.argument == argument, (argument, str(error.value))
        assert str(error.value).startswith(f"{argument}: expected ")


def test_non_finite_input_and_overflow(panda_map):
    n = panda_map.n_params
    theta = np.zeros(n)
    theta[3] = np.nan
    with pytest.raises(ai.NonFiniteValue, match="coordinates"):
        panda_map.to_parameters(theta)
    with pytest.raises(ai.NonFiniteValue, match="gradient"):
        panda_map.pullback(np.zeros(n), np.full(n, np.inf))
    huge = np.zeros(n)
    huge[0] = 400.0  # m = e^{800} overflows
    with (
        pytest.raises(ai.NonFiniteValue, match="coordinates"),
        np.errstate(over="ignore", invalid="ignore"),
    ):
        panda_map.to_parameters(huge)


def test_physical_violations_reports_exactly_the_bodies_within_the_tolerance(robots):
    """``tolerance`` is the margin on ``λ_min(J_b)``: a body whose margin lies below it is
    reported, one above it is not (bracketing each body's margin by ±1 %)."""
    regressor = ai.Regressor(robots["paper_2dof"])
    pi = regressor.true_parameters()
    margins = physical_margin(regressor, pi)
    order = np.argsort(margins)
    assert margins[order[0]] < 0.99 * margins[order[1]]  # distinct: a bracket separates them
    assert physical_violations(regressor, pi, tolerance=0.99 * margins[order[0]]) == []
    below_second = physical_violations(regressor, pi, tolerance=0.99 * margins[order[1]])
    assert len(below_second) == 1
    assert len(physical_violations(regressor, pi, tolerance=1.01 * margins[order[1]])) == 2
    with pytest.raises(ai.InvalidArgument, match="^tolerance: "):
        physical_violations(regressor, pi, tolerance=-1.0)


def test_log_cholesky_trust_region_bounds_each_coordinate_step(robots):
    """A gradient far too large for one step moves no log-Cholesky coordinate by more
    than :data:`LOG_CHOLESKY_TRUST`, the largest by exactly that, along the direction the
    small gradient gives (the step is linear in the gradient at a fixed ``θ``)."""
    from adaptive_interaction.control.laws import LOG_CHOLESKY_TRUST, LogCholeskyLaw
    from adaptive_interaction.control.limits import Limits

    regressor = ai.Regressor(robots["paper_2dof"])
    pi = regressor.true_parameters()
    gain = np.eye(regressor.n_params) * 1e-2
    gradient = np.random.default_rng(0).normal(size=regressor.n_params)

    def step(scale: float) -> np.ndarray:
        law = LogCholeskyLaw(regressor, pi, gain)
        out = np.zeros(regressor.n_params)
        law.advance(pi, scale * gradient, out, Limits((), np.zeros(0)), np.zeros(2), 1e-3)
        law.commit()
        return law.theta - law.initial

    probe = np.max(np.abs(step(1.0)))
    small, large = step(0.2 * LOG_CHOLESKY_TRUST / probe), step(1e6)
    assert np.max(np.abs(small)) < LOG_CHOLESKY_TRUST  # untouched by the region
    assert np.max(np.abs(large)) == pytest.approx(LOG_CHOLESKY_TRUST, rel=1e-12)
    np.testing.assert_allclose(
        large, LOG_CHOLESKY_TRUST * small / np.max(np.abs(small)), rtol=1e-9, atol=1e-14
    )  # 1e-9: θ + step rounds at ~1e-16 |θ| on steps of ~1e-2


def test_the_map_keeps_few_buffers_and_evaluates_fresh_ones(panda_map):
    """The map keeps its per-body views of the buffers it is handed (the control step hands
    it the same few every step), but no more than a handful: forty calls, each with a new
    output and new coordinates, leave at most that many kept, and each result is the map of
    its own coordinates (a view kept for an array no longer in use would write elsewhere)."""
    from adaptive_interaction.dynamics.log_cholesky_bodies import KEPT_ARRAYS

    reference = [panda_map.to_parameters(random_coordinates(panda_map, seed)) for seed in range(3)]
    for k in range(40):
        theta = random_coordinates(panda_map, k % 3)
        out = np.empty(panda_map.n_params)
        assert panda_map.to_parameters(theta, out=out) is out
        np.testing.assert_array_equal(out, reference[k % 3])  # same θ, same operations
        assert len(panda_map._bodies._kept) <= KEPT_ARRAYS


@pytest.mark.parametrize("nonnegative", ["log", "clip"])
def test_nonnegative_entries_map_exactly_the_indices_given(nonnegative):
    """The friction / armature part of the map acts entry by entry on the indices it is
    given, whatever their runs: after 10 inertial entries, ``[c, free, c, c, free, c]``
    (runs of one and two). The constrained entries map by ``e^θ`` (log) or ``max(θ, 0)``
    (clip), the free ones are ``π = θ``; the inverse, the pullback, the Jacobian's
    diagonal and the projection follow the same split. (The library's regressors give one
    run; the class does not rely on it.)"""
    from adaptive_interaction.dynamics.nonnegative_entries import NonnegativeEntries

    n, constrained = 16, np.array([10, 12, 13, 15])
    entries = NonnegativeEntries(n, 10, constrained, nonnegative)
    mask = np.zeros(n, dtype=bool)
    mask[constrained] = True
    free, part = ~mask & (np.arange(n) >= 10), slice(10, n)
    theta = np.full(n, np.nan)  # the inertial entries are not this part's
    theta[part] = [-0.5, 0.7, 0.3, -1.2, -0.4, 0.9]
    pi = np.full(n, np.nan)
    entries.parameters(theta, pi)
    expected = theta.copy()
    expected[mask] = np.exp(theta[mask]) if nonnegative == "log" else np.maximum(theta[mask], 0)
    np.testing.assert_allclose(pi[part], expected[part], rtol=1e-15, atol=0)
    assert np.all(np.isnan(pi[:10]))  # nothing written before n_inertial
    log = nonnegative == "log"
    back = np.full(n, np.nan)
    entries.coordinates(np.where(mask, np.abs(theta) + 0.1, theta), back)
    inverse = np.where(mask, np.log(np.abs(theta) + 0.1) if log else np.abs(theta) + 0.1, theta)
    np.testing.assert_allclose(back[part], inverse[part], rtol=1e-15, atol=0)
    gradient = np.linspace(-1.0, 1.0, n)
    pulled = np.full(n, np.nan)
    entries.pullback(gradient, pi, pulled)
    slope = np.where(mask & log, pi, 1.0)  # ∂π/∂θ: π on the log entries, else 1
    np.testing.assert_allclose(pulled[part], (slope * gradient)[part], rtol=1e-15, atol=0)
    np.testing.assert_allclose(entries.jacobian_diagonal(theta), slope[part], rtol=1e-15)
    projected = theta.copy()
    entries.project(projected)
    clipped = np.where(mask & (not log), np.maximum(theta, 0.0), theta)
    np.testing.assert_array_equal(projected[part], clipped[part])
    assert np.all(projected[free] == theta[free])
