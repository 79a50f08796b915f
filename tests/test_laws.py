"""The parameter laws of (8) on their own: :class:`EuclideanLaw` and :class:`LogCholeskyLaw`.

Each law is checked against its documented formula written out densely here (``K_πa⁻¹ g``;
``θ⁺ = θ + K_θ⁻¹ (∂π/∂θ)ᵀ g`` with ``K_θ = J₀ᵀ K_π J₀ + μ I``), step by step, so that a
wrong buffer, a stale cache or a wrong block shows as a wrong number.
"""

from __future__ import annotations

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.control.laws import (
    LOG_CHOLESKY_FLOOR,
    LOG_CHOLESKY_RELINEARIZATION,
    LOG_CHOLESKY_TRUST,
    EuclideanLaw,
    LogCholeskyLaw,
)
from adaptive_interaction.control.limits import Limits
from adaptive_interaction.control.safeguards import limits_of

# Dense products and one inverse of a well-conditioned matrix (condition < 1e2 here): the
# elementwise and the matrix forms agree to a few ulps of the largest term.
RTOL = 1e-13
#: No safeguard: the laws' own step.
NO_LIMITS = Limits((), np.zeros(0))


@pytest.fixture(scope="module")
def regressor(paper_robot: ai.Robot) -> ai.Regressor:
    return ai.Regressor(paper_robot)


def _spd(p: int, seed: int) -> np.ndarray:
    """A symmetric positive definite, non-diagonal ``K_π`` (eigenvalues in [1, 3])."""
    rng = np.random.default_rng(seed)
    basis, _ = np.linalg.qr(rng.normal(size=(p, p)))
    return basis @ np.diag(np.linspace(1.0, 3.0, p)) @ basis.T


# ---------------------------------------------------------------------- Euclidean law (8)
@pytest.mark.parametrize("k_pi_kind", ["scalar", "vector", "diagonal matrix", "matrix"])
@pytest.mark.parametrize("k_h", [2e-3, (1e-3, 4e-3)])
def test_euclidean_law_is_the_block_diagonal_gain(regressor, k_pi_kind, k_h):
    """``Δπ̂_a = diag(K_π⁻¹, K_h⁻¹, 0) g`` in the free phase; in ``identify`` the wrench
    block is zero; the constant entry of ``π̂_a`` never moves."""
    p, r = regressor.n_params, 2
    k_pi = {
        "scalar": 2.0,
        "vector": np.linspace(0.5, 4.0, p),
        "diagonal matrix": np.diag(np.linspace(0.5, 4.0, p)),
        "matrix": _spd(p, 4),
    }[k_pi_kind]
    law = EuclideanLaw(ai.Gains(k_pi=k_pi, k_h=k_h), p, r)
    dense_k_pi = np.asarray(k_pi) * np.eye(p) if np.ndim(k_pi) < 2 else np.asarray(k_pi)
    np.testing.assert_allclose(law.inverse_parameter_gain, np.linalg.inv(dense_k_pi), rtol=RTOL)
    np.testing.assert_array_equal(law.inverse_wrench_gain, 1.0 / np.broadcast_to(k_h, (r,)))
    uniform = np.ndim(k_h) == 0
    assert law.wrench_gain_uniform is uniform
    dt = 1e-3
    assert law.wrench_scale(dt) == (dt / k_h if uniform else dt)

    gain = np.zeros((p + r + 1, p + r + 1))
    gain[:p, :p] = np.linalg.inv(dense_k_pi)
    gain[p : p + r, p : p + r] = np.diag(1.0 / np.broadcast_to(k_h, (r,)))
    gradient = np.random.default_rng(2).normal(size=p + r + 1)
    out = np.full(p + r + 1, np.nan)  # every entry is written
    law.advance(gradient, out, adapt_wrench=True)
    scale = float(np.max(np.abs(gain @ gradient)))
    np.testing.assert_allclose(out, gain @ gradient, rtol=0, atol=RTOL * scale)
    assert out[-1] == 0.0  # the constant 1 multiplying K_D σ
    assert np.all(out[p : p + r] != 0.0)
    law.advance(gradient, out, adapt_wrench=False)
    np.testing.assert_allclose(out[:p], (gain @ gradient)[:p], rtol=0, atol=RTOL * scale)
    np.testing.assert_array_equal(out[p:], 0.0)  # ĥ held while identifying


def test_euclidean_law_refuses_gains_of_the_wrong_size(regressor):
    p = regressor.n_params
    with pytest.raises(ai.InvalidArgument, match=rf"gains\.k_pi.*\({p}, {p}\).*\(3, 3\)") as info:
        EuclideanLaw(ai.Gains(k_pi=np.eye(3)), p, 2)
    assert info.value.argument == "gains.k_pi"
    with pytest.raises(ai.InvalidArgument, match="gains.k_pi") as info:
        EuclideanLaw(ai.Gains(k_pi=np.ones(3)), p, 2)
    assert info.value.argument == "gains.k_pi"
    with pytest.raises(ai.InvalidArgument, match="gains.k_h") as info:
        EuclideanLaw(ai.Gains(k_h=(1e-3, 2e-3, 3e-3)), p, 2)
    assert info.value.argument == "gains.k_h"


# ---------------------------------------------------------------------- log-Cholesky law
def _expected_gain(law: LogCholeskyLaw, inverse_parameter_gain: np.ndarray) -> np.ndarray:
    """``K_θ⁻¹`` with ``K_θ = J₀ᵀ K_π J₀ + μ I`` and ``μ = 1e-3 λ_max(J₀ᵀ K_π J₀)`` (the
    floor of :meth:`LogCholeskyLaw.set_gain`'s docstring), ``J₀`` at ``θ(0)``."""
    jacobian = law.map.jacobian(law.initial)
    k_theta = jacobian.T @ np.linalg.inv(inverse_parameter_gain) @ jacobian
    k_theta = 0.5 * (k_theta + k_theta.T)
    mu = 1e-3 * np.linalg.eigvalsh(k_theta)[-1]
    return np.linalg.inv(k_theta + mu * np.eye(len(law.initial)))


def _expected_step(law, gain, theta, gradient):
    """``θ⁺ − θ = K_θ⁻¹ (∂π/∂θ)ᵀ g`` at ``θ`` (no guard, inside the trust region)."""
    return gain @ (law.map.jacobian(theta).T @ gradient)


# The floor makes K_θ's condition ≤ 1e3: the dense inverse and the law's agree to
# ~1e3 ε relative; 1e-10 relative leaves a margin of 1e3.
LC_RTOL = 1e-10


def test_log_cholesky_constants_are_the_documented_ones():
    """0.05 per step in the log coordinates (a 5 % change) and the gain's floor 1e-3."""
    assert LOG_CHOLESKY_TRUST == 0.05
    assert LOG_CHOLESKY_FLOOR == 1e-3


def test_log_cholesky_law_steps_are_the_gradient_steps_of_the_docstring(regressor):
    """Five steps: each moves ``θ`` by ``K_θ⁻¹ (∂π/∂θ(θ_k))ᵀ g_k`` (the pullback at the
    *current* ``θ``, the gain at ``θ(0)``), and writes ``π(θ⁺) − current`` (``current`` the
    controller's ``π̂``, here ``π(θ_k)``), with ``law.parameters = π(θ⁺)`` until commit."""
    p = regressor.n_params
    pi0 = regressor.true_parameters()
    inverse_gain = np.diag(np.linspace(0.5, 2.0, p)) * 1e-2  # a non-uniform K_π⁻¹
    law = LogCholeskyLaw(regressor, pi0, inverse_gain)
    initial = law.map.to_coordinates(pi0)
    np.testing.assert_array_equal(law.initial, initial)
    np.testing.assert_array_equal(law.theta, initial)
    gain = _expected_gain(law, inverse_gain)
    rng = np.random.default_rng(5)
    theta, current = initial.copy(), pi0.copy()
    for _ in range(5):
        gradient = 0.1 * rng.normal(size=p)
        step = _expected_step(law, gain, theta, gradient)
        assert np.max(np.abs(step)) < 0.5 * LOG_CHOLESKY_TRUST  # inside the trust region
        out = np.full(p, np.nan)
        law.advance(current, gradient, out, NO_LIMITS, np.zeros(2), 1e-3)
        expected = law.map.to_parameters(theta + step)
        np.testing.assert_allclose(law.parameters, expected, rtol=LC_RTOL, atol=1e-15)
        np.testing.assert_allclose(
            out, expected - current, rtol=0, atol=LC_RTOL * np.abs(pi0).max()
        )
        np.testing.assert_array_equal(law.theta, theta)  # not moved before commit
        law.commit()
        np.testing.assert_allclose(law.theta, theta + step, rtol=LC_RTOL, atol=1e-15)
        theta, current = law.theta.copy(), law.map.to_parameters(law.theta)
    assert np.max(np.abs(theta - initial)) > 1e-4  # it moved
    np.testing.assert_array_equal(law.initial, initial)  # θ(0) is kept


def test_set_gain_uses_the_initial_jacobian(regressor):
    """``set_gain`` rebuilds ``K_θ`` at ``θ(0)``, not at the current ``θ``."""
    p = regressor.n_params
    pi0 = regressor.true_parameters()
    law = LogCholeskyLaw(regressor, pi0, np.eye(p) * 1e-2)
    rng = np.random.default_rng(6)
    out = np.zeros(p)
    for _ in range(3):
        current = law.map.to_parameters(law.theta)
        law.advance(current, 1e-2 * rng.normal(size=p), out, NO_LIMITS, np.zeros(2), 1e-3)
        law.commit()
    new_inverse = np.diag(np.linspace(1.0, 3.0, p)) * 1e-3
    law.set_gain(new_inverse)
    gain = _expected_gain(law, new_inverse)
    theta = law.theta.copy()
    gradient = 1e-3 * rng.normal(size=p)
    law.advance(law.map.to_parameters(theta), gradient, out, NO_LIMITS, np.zeros(2), 1e-3)
    law.commit()
    step = _expected_step(law, gain, theta, gradient)
    np.testing.assert_allclose(law.theta - theta, step, rtol=LC_RTOL, atol=1e-15)


def test_cancel_commit_reset_and_set_parameters(regressor):
    """``cancel`` drops an advance (``commit`` then keeps ``θ``, and a repeated advance is
    the same step); ``commit`` without an advance does nothing; ``reset`` returns to
    ``θ(0)`` and steps as a fresh law; ``set_parameters`` restarts from ``θ(π)``."""
    p = regressor.n_params
    pi0 = regressor.true_parameters()
    inverse_gain = np.eye(p) * 1e-2
    law = LogCholeskyLaw(regressor, pi0, inverse_gain)
    gain = _expected_gain(law, inverse_gain)
    gradient = 1e-3 * np.random.default_rng(7).normal(size=p)
    sigma = np.zeros(2)
    first, again = np.zeros(p), np.zeros(p)
    law.advance(pi0, gradient, first, NO_LIMITS, sigma, 1e-3)
    law.cancel()
    law.commit()
    np.testing.assert_array_equal(law.theta, law.initial)
    law.advance(pi0, gradient, again, NO_LIMITS, sigma, 1e-3)
    np.testing.assert_array_equal(again, first)  # the cancelled advance left no trace
    law.commit()
    moved = law.theta.copy()
    law.commit()  # nothing to commit
    np.testing.assert_array_equal(law.theta, moved)
    assert np.max(np.abs(moved - law.initial)) > 0.0

    # reset: θ(0) again, stepping as a fresh law, and θ(0) is not aliased by θ.
    for _ in range(2):
        law.advance(law.map.to_parameters(law.theta), gradient, again, NO_LIMITS, sigma, 1e-3)
        law.commit()
    law.reset()
    np.testing.assert_array_equal(law.theta, law.initial)
    initial = law.initial.copy()
    fresh = LogCholeskyLaw(regressor, pi0, inverse_gain)
    expected = np.zeros(p)
    for _ in range(3):
        fresh.advance(
            fresh.map.to_parameters(fresh.theta), gradient, expected, NO_LIMITS, sigma, 1e-3
        )
        law.advance(law.map.to_parameters(law.theta), gradient, again, NO_LIMITS, sigma, 1e-3)
        np.testing.assert_array_equal(again, expected)  # the same operations in order
        fresh.commit()
        law.commit()
    np.testing.assert_array_equal(law.initial, initial)

    # set_parameters: θ = θ(π₁), and the next step is taken at θ(π₁) (its own π, Jacobian).
    pi1 = law.map.to_parameters(law.initial + 0.1 * np.random.default_rng(8).normal(size=p))
    law.set_parameters(pi1)
    theta1 = law.map.to_coordinates(pi1)
    np.testing.assert_array_equal(law.theta, theta1)
    law.advance(pi1, gradient, again, NO_LIMITS, sigma, 1e-3)
    step = _expected_step(law, gain, theta1, gradient)
    np.testing.assert_allclose(
        again, law.map.to_parameters(theta1 + step) - pi1, rtol=0, atol=LC_RTOL * np.abs(pi1).max()
    )
    law.commit()
    np.testing.assert_allclose(law.theta, theta1 + step, rtol=LC_RTOL, atol=1e-15)


def test_an_overflowing_step_holds_the_estimate(regressor):
    """A ``θ`` whose ``exp`` overflows (``α = 400``: ``m = e^{800}``): the step writes a zero
    increment, ``parameters`` is the current ``π̂``, and commit keeps ``θ``; from a
    restarted ``θ`` the law steps normally again."""
    p = regressor.n_params
    pi0 = regressor.true_parameters()
    law = LogCholeskyLaw(regressor, pi0, np.eye(p) * 1e-2)
    huge = law.initial.copy()
    huge[0] = 400.0
    law.theta = huge.copy()
    out = np.full(p, np.nan)
    gradient = 1e-3 * np.random.default_rng(9).normal(size=p)
    with np.errstate(over="ignore", invalid="ignore"):
        law.advance(pi0, gradient, out, NO_LIMITS, np.zeros(2), 1e-3)
    np.testing.assert_array_equal(out, 0.0)
    np.testing.assert_array_equal(law.parameters, pi0)
    law.commit()
    np.testing.assert_array_equal(law.theta, huge)
    law.set_parameters(pi0)
    fresh = LogCholeskyLaw(regressor, pi0, np.eye(p) * 1e-2)
    expected = np.zeros(p)
    fresh.advance(pi0, gradient, expected, NO_LIMITS, np.zeros(2), 1e-3)
    law.advance(pi0, gradient, out, NO_LIMITS, np.zeros(2), 1e-3)
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-15 * np.abs(pi0).max())


def test_guard_acts_on_theta_before_the_trust_region(regressor, paper_robot):
    """Dead zone: no step while ``‖σ‖ <`` the zone. Leakage ``ρ``: the step is
    ``K_θ⁻¹ Jᵀ g − ρ dt (θ − θ(0))``, toward ``θ(0)`` in the log coordinates."""
    p = regressor.n_params
    pi0 = regressor.true_parameters()
    inverse_gain = np.eye(p) * 1e-2
    estimates = np.concatenate([pi0, np.zeros(2)])

    def guard(**settings: float) -> Limits:
        return limits_of(
            ai.Safeguards(**settings), regressor.parameter_names, ("fx", "fz"), 2, estimates
        )

    gradient = 1e-3 * np.random.default_rng(10).normal(size=p)
    out = np.zeros(p)
    law = LogCholeskyLaw(regressor, pi0, inverse_gain)
    zone = guard(dead_zone=1.0)
    law.advance(pi0, gradient, out, zone, np.array([0.6, 0.7]), 1e-3)  # ‖σ‖ = 0.92 < 1
    law.commit()
    np.testing.assert_array_equal(law.theta, law.initial)
    law.advance(pi0, gradient, out, zone, np.array([0.6, 0.9]), 1e-3)  # ‖σ‖ = 1.08
    law.commit()
    assert np.max(np.abs(law.theta - law.initial)) > 0.0

    rho, dt = 5.0, 1e-3
    law = LogCholeskyLaw(regressor, pi0, inverse_gain)
    gain = _expected_gain(law, inverse_gain)
    offset = 0.2 * np.random.default_rng(11).normal(size=p)
    offset[0 : 10 * law.map.n_bodies : 10] = 0.0  # the log-masses kept: K_θ stays at θ(0)
    theta1 = law.initial + offset
    law.set_parameters(law.map.to_parameters(theta1))
    theta1 = law.theta.copy()
    leaky = guard(leakage=rho)
    law.advance(law.map.to_parameters(theta1), gradient, out, leaky, np.ones(2), dt)
    law.commit()
    step = _expected_step(law, gain, theta1, gradient) - rho * dt * (theta1 - law.initial)
    assert np.max(np.abs(step)) < LOG_CHOLESKY_TRUST
    np.testing.assert_allclose(law.theta - theta1, step, rtol=LC_RTOL, atol=1e-15)


def test_log_cholesky_rate_follows_a_body_whose_mass_grows_eightfold(regressor):
    """A payload the model lacks makes a body many times heavier: with ``K_θ`` fixed at
    ``π̂(0)`` the mass's rate would grow as ``(m / m₀)²`` (``π ∝ e^{2α}``), 200× here.
    Linearised again whenever ``α`` has moved 0.3 (the identification of one's own arm runs
    it so), it stays within ``e^{4 · 0.35} = 4.06``
    of the Euclidean law's ``K_π⁻¹ g`` (0.3 between linearisations, plus at most one
    trust-region step of 0.05), and above the ``e^{−4 · 0.35}`` it would fall to as the
    body grows lighter."""
    p = regressor.n_params
    pi0 = regressor.true_parameters()
    inverse_gain = np.eye(p) * 1e-2
    mass = regressor.parameter_names.index("link2.m")
    out, current = np.zeros(p), pi0.copy()
    for sign in (1.0, -1.0):
        law = LogCholeskyLaw(regressor, current, inverse_gain, LOG_CHOLESKY_RELINEARIZATION)
        gradient = np.zeros(p)
        gradient[mass] = sign
        euclidean = (inverse_gain @ gradient)[mass]
        ratios, start = [], current[mass]
        while current[mass] / start < 8.0 and start / current[mass] < 8.0:
            law.advance(current, gradient, out, NO_LIMITS, np.ones(2), 1e-3)
            law.commit()
            current = current + out
            ratios.append(out[mass] / euclidean)
        assert len(ratios) > 100  # the mass moved by many steps, not one
        assert np.exp(-4 * 0.35) < min(ratios) and max(ratios) < np.exp(4 * 0.35)


def test_log_cholesky_law_refuses_a_base_regressor(paper_robot):
    base = ai.Regressor(paper_robot, base=True)
    with pytest.raises(ai.InvalidArgument) as info:
        LogCholeskyLaw(base, np.zeros(base.n_params), np.eye(base.n_params))
    assert info.value.argument == "parametrization"
    assert str(info.value) == (
        "parametrization: expected 'euclidean' with a base-parameter regressor "
        "(log-Cholesky coordinates are per body), got 'log-cholesky'"
    )


def test_commit_before_any_advance_keeps_theta(regressor):
    """A fresh law has nothing to commit: ``θ`` stays ``θ(0)`` (not the scratch buffer)."""
    pi0 = regressor.true_parameters()
    law = LogCholeskyLaw(regressor, pi0, np.eye(regressor.n_params) * 1e-2)
    law.commit()
    np.testing.assert_array_equal(law.theta, law.initial)
    np.testing.assert_allclose(law.map.to_parameters(law.theta), pi0, rtol=1e-12, atol=1e-15)
