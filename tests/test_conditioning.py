"""Identification samples: zero-phase filtering, derivatives, grids, lags, model bounds.

Synthetic records of the paper arm: an exciting motion, the torque of its exact dynamics
(the regressor times the true parameters), and the measurement the way a sensor gives it
(white velocity noise, a jittery clock, a late sample). Tolerances come from the noise
and the filter: at the cutoff ``f_c`` a white noise of deviation ``s`` keeps about
``s sqrt(2 f_c dt)`` of it, and the filter passes the motion unchanged to 1e-9.
"""

from __future__ import annotations

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.estimation import (
    aligned_samples,
    guarded_identification,
    identification_cutoff,
    identification_samples,
    model_bounds,
    prior_base_covariance,
)
from adaptive_interaction.estimation.conditioning import CUTOFF_FACTOR, motion_bandwidth
from adaptive_interaction.estimation.offline_fit import stacked_regressor

DT = 1e-3


def motion(duration: float = 15.0) -> ai.reference.ExcitingTrajectory:
    """The paper-adaptive scenario's 15 s optimal motion (harmonics up to 3.4 rad/s)."""
    return ai.scenarios.get("paper-adaptive").identification.free_motion


def record(
    velocity_noise: float = 0.0,
    jitter: float = 0.0,
    lag: int = 0,
    seed: int = 0,
    parameters: np.ndarray | None = None,
):
    """``(t, q, dq, tau, ddq_d, truth)``: the motion sampled at (jittered) control times,
    the torque held over each period (the dynamics at the period's middle, exact to
    O(dt²)), the measured state ``lag`` periods late and noisy."""
    rng = np.random.default_rng(seed)
    free = motion()
    periods = DT * (1.0 + jitter * rng.uniform(-1.0, 1.0, round(free.duration / DT)))
    t = np.concatenate([[0.0], np.cumsum(periods)])
    t = t[t <= free.duration]
    regressor = ai.Regressor(ai.load_robot("paper_2dof"))
    truth = regressor.true_parameters() if parameters is None else parameters
    samples = [free.sample(time) for time in t]
    q = np.array([s[0] for s in samples])
    dq = np.array([s[1] for s in samples])
    ddq_d = np.array([s[2] for s in samples])
    middle = [free.sample(time) for time in np.append(0.5 * (t[:-1] + t[1:]), t[-1])]
    tau = np.array([regressor(m[0], m[1], m[1], m[2]) @ truth for m in middle])
    measured_q, measured_dq = q.copy(), dq + velocity_noise * rng.standard_normal(dq.shape)
    if lag:
        measured_q[lag:], measured_dq[lag:] = q[:-lag], measured_dq[:-lag].copy()
    return t, measured_q, measured_dq, tau, ddq_d, (q, dq, ddq_d)


def test_the_bandwidth_is_the_motions_highest_harmonic() -> None:
    """The reference's bandwidth is its top harmonic, 3.4 rad/s (0.53 Hz), plus the window's
    spread, to the spectrum's resolution (1/T = 0.067 Hz)."""
    t, *_, ddq_d, _ = record()
    top = float(np.max(motion().frequencies)) / (2.0 * np.pi)
    assert top <= motion_bandwidth(t, ddq_d) <= top + 3.0 / t[-1]
    assert identification_cutoff(t, ddq_d) == pytest.approx(
        CUTOFF_FACTOR * motion_bandwidth(t, ddq_d)
    )


@pytest.mark.parametrize("jitter", [0.0, 0.2])
def test_filtered_samples_are_the_motion_with_the_noise_cut(jitter: float) -> None:
    """At 2e-3 rad/s of white velocity noise: ``q̇`` within 4 ``s sqrt(2 f_c dt)`` of the
    truth, ``q̈`` within 4 (2π f_c) times that (the filter's band times the noise left),
    where differentiating the raw velocity leaves a noise of ``s / (sqrt 2 dt)`` = 1.4
    rad/s². With 20 % clock jitter the same: the samples are on a uniform grid (against
    jittered times a derivative would carry 20 % of ``q̈`` as noise)."""
    s = 2e-3
    t, q, dq, tau, ddq_d, _ = record(velocity_noise=s, jitter=jitter)
    cutoff = identification_cutoff(t, ddq_d)
    samples = identification_samples(t, q, dq, tau, cutoff)
    free = motion()
    truth = [free.sample(time) for time in samples.t]
    left = s * np.sqrt(2.0 * cutoff * DT)
    assert np.max(np.abs(samples.dq - [x[1] for x in truth])) < 4.0 * left
    assert np.max(np.abs(samples.ddq - [x[2] for x in truth])) < 4.0 * 2.0 * np.pi * cutoff * left
    assert np.max(np.abs(samples.q - [x[0] for x in truth])) < 1e-6  # no phase lag
    assert 1.0 / (s / (np.sqrt(2.0) * DT)) < 1.0  # (the raw derivative's noise, for scale)


def test_the_torque_is_the_mean_over_each_stencil() -> None:
    """Without noise the filtered torque is the dynamics at the sample (the held torque's
    mean over ``[u_{k−1}, u_{k+1}]``, then a filter that passes the motion), also with a
    jittery clock: to 5e-5 of the torque's scale. What is left is what the filter takes
    from the dynamics' own harmonics above the cutoff (gravity's ``sin q`` and the
    quadratic velocity terms of a 0.53 Hz motion reach past 3.3 Hz): 1.1e-5 measured, the
    same with and without jitter (the grid's interpolation adds nothing visible)."""
    regressor = ai.Regressor(ai.load_robot("paper_2dof"))
    for jitter in (0.0, 0.2):
        t, q, dq, tau, ddq_d, _ = record(jitter=jitter)
        samples = identification_samples(t, q, dq, tau, identification_cutoff(t, ddq_d))
        W = stacked_regressor(regressor, samples.q, samples.dq, samples.ddq)
        predicted = (W @ regressor.true_parameters()).reshape(samples.tau.shape)
        assert np.max(np.abs(predicted - samples.tau)) < 5e-5 * np.max(np.abs(tau))


@pytest.mark.parametrize("lag", [0, 1, 2])
def test_the_measurement_delay_is_found(lag: int) -> None:
    regressor = ai.Regressor(ai.load_robot("paper_2dof"))
    t, q, dq, tau, ddq_d, _ = record(velocity_noise=1e-3, lag=lag)
    samples = aligned_samples(regressor, (t, q, dq, tau), identification_cutoff(t, ddq_d))
    assert samples.lag == lag


def test_the_coulomb_sign_is_filtered_in_parallel() -> None:
    """The Coulomb columns of the stacked regressor are the filtered sign, where given."""
    robot = ai.load_robot("paper_2dof")
    robot.model.friction[:] = 0.2
    regressor = ai.Regressor(robot, coulomb_friction=True)
    t, q, dq, tau, ddq_d, _ = record()
    samples = identification_samples(
        t, q, dq, tau, identification_cutoff(t, ddq_d), coulomb_velocity=0.01
    )
    W = stacked_regressor(regressor, samples.q, samples.dq, samples.ddq, samples.coulomb)
    columns = [i for i, name in enumerate(regressor.parameter_names) if name.endswith(".fc")]
    blocks = W.reshape(len(samples), 2, -1)
    np.testing.assert_array_equal(blocks[:, [0, 1], columns], samples.coulomb)


def test_bad_conditioning_arguments_are_named() -> None:
    t, q, dq, tau, _, _ = record()
    with pytest.raises(ai.InvalidArgument, match="cutoff"):
        identification_samples(t, q, dq, tau, 300.0)
    with pytest.raises(ai.InvalidArgument, match="lag"):
        identification_samples(t, q, dq, tau, 3.0, lag=-1)
    with pytest.raises(ai.InvalidArgument, match="q, dq, tau"):
        identification_samples(t, q, dq[:-1], tau, 3.0)
    with pytest.raises(ai.InvalidArgument, match="t"):
        identification_samples(t[:40], q[:40], dq[:40], tau[:40], 3.0)


def _payload_parameters() -> np.ndarray:
    robot = ai.load_robot("paper_2dof").with_payload(0.5)
    return ai.Regressor(robot).true_parameters()


def test_the_fit_replaces_a_wrong_prior_within_its_covariance() -> None:
    """An unknown 0.5 kg payload, 1e-3 rad/s of noise: the fit is accepted, and every base
    parameter is within 4 of its reported standard deviations of the truth (and the
    held-out error far below the prior's)."""
    regressor = ai.Regressor(ai.load_robot("paper_2dof"))
    truth = _payload_parameters()
    t, q, dq, tau, ddq_d, _ = record(velocity_noise=1e-3, parameters=truth)
    samples = identification_samples(t, q, dq, tau, identification_cutoff(t, ddq_d))
    prior = regressor.true_parameters()
    result = guarded_identification(regressor, samples, prior)
    assert result.accepted and result.held_out_fit < 0.1 * result.held_out_prior
    base = ai.dynamics.BaseParameters.of(regressor)
    error = base.matrix @ (result.parameters - truth)
    deviation = np.sqrt(np.diag(result.base_covariance))
    assert np.all(np.abs(error) <= 4.0 * deviation + 1e-9 * np.abs(base.matrix @ truth))


def test_the_fit_does_not_replace_an_exact_prior() -> None:
    """With the prior exact, a fit of noisy data cannot predict better: it is refused."""
    regressor = ai.Regressor(ai.load_robot("paper_2dof"))
    rng = np.random.default_rng(3)
    t, q, dq, tau, ddq_d, _ = record(velocity_noise=1e-3)
    tau = tau + 0.05 * rng.standard_normal(tau.shape)
    samples = identification_samples(t, q, dq, tau, identification_cutoff(t, ddq_d))
    prior = regressor.true_parameters()
    result = guarded_identification(regressor, samples, prior)
    assert not result.accepted and result.base_covariance is None
    np.testing.assert_array_equal(result.parameters, prior)
    assert result.held_out_fit >= result.held_out_prior


def test_model_bounds_by_hand() -> None:
    """One joint, one component: ``P = 1/J``, ``s² = (Y/J)² C``; after a tare at the same
    state nothing is left (the tare took the same error out)."""
    J = np.array([[[2.0]]])
    Y = np.array([[[3.0, 0.0]]])
    C = np.diag([0.04, 1.0])
    expected = 3.0 * np.sqrt((3.0 / 2.0) ** 2 * 0.04)
    np.testing.assert_allclose(model_bounds(J, Y, C), [[expected]], rtol=1e-14)
    np.testing.assert_allclose(model_bounds(J, Y, C, tare=(J[0], Y[0])), [[0.0]], atol=1e-15)
    other = np.array([[1.0, 0.0]])  # a tare where the first parameter weighs a third
    np.testing.assert_allclose(
        model_bounds(J, Y, C, tare=(J[0], other)), [[3.0 * 0.5 * 0.2 * 2.0]], rtol=1e-14
    )
    assert np.isinf(model_bounds(np.zeros((1, 1, 1)), Y, C)).all()


def test_the_prior_covariance_scales_each_body_together() -> None:
    """Body factors of deviation ε: ``Cov(π_b) = ε² π_b π_bᵀ``, so a torque ``Y π`` from
    one body has deviation ``ε |Y_b π_b|``."""
    regressor = ai.Regressor(ai.load_robot("paper_2dof"))
    base = ai.dynamics.BaseParameters.of(regressor)
    prior = regressor.true_parameters()
    covariance = prior_base_covariance(base, prior, regressor.n_inertial, 0.01)
    Y = regressor(np.array([0.3, -1.2]), np.zeros(2), np.zeros(2), np.zeros(2))
    Y_b = base.select(Y)
    variance = np.diag(Y_b @ covariance @ Y_b.T)
    by_body = [Y[:, i : i + 10] @ prior[i : i + 10] for i in range(0, regressor.n_inertial, 10)]
    np.testing.assert_allclose(variance, 1e-4 * np.sum(np.square(by_body), axis=0), rtol=1e-9)
