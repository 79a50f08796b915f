"""The floor of each target row in Python: the fewest calls the equations need, inlined.

Examples:
    python benchmarks/floors.py                  # Panda and xArm7, 9 runs of 300 batches
    python benchmarks/floors.py --robots ur5 panda --runs 5

For the regressor (eq. 2), the free step (laws 7–8), the free step in log-Cholesky
coordinates, the contact step (laws 14–15) and the free step with every safeguard (leakage,
box, force ball, torque limit), each *floor* is the library's own arithmetic with
everything else taken away: no class, no method call, no shape or dtype check, no phase
logic, no guard; the controller's own mixing matrix, polarised model copies and buffers,
preallocated; one finite test of the inputs (regressor) or of the torque (steps), which
the library's contract needs. What is left is the unavoidable sequence: Pinocchio's calls
(two polarised regressors or two RNEA passes, one Jacobian) and the NumPy calls of the
equations (the mixing product, the subtraction of the two regressors, the friction
diagonals, ``Y_aᵀ σ dt``, the gain, ``π̂ + Δπ̂``, ``Y_a π̂_a``, the finite test; with
log-Cholesky the map's pullback, ``K_θ⁻¹``, the trust region and ``π(θ⁺)``). Each floor
computes the library's torque (and the log-Cholesky floor its ``θ`` and ``π̂``) bit for bit
(tests/test_floors.py holds them to it), so it is not a straw man.

A floor above its target says that this formulation (NumPy on preallocated buffers) cannot
meet the target on this machine, however its Python is arranged; another arithmetic (Python
floats for short vectors, fused products) or compiled code could. Ratios are against one
``pin.computeJointTorqueRegressor`` call measured in the same run, as in ``bench_step.py``.
Not part of the package; nothing here is a timed test.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass

import harness  # this folder is on sys.path when the script runs
import numpy as np
import pinocchio as pin

from adaptive_interaction import scenarios
from adaptive_interaction.control import AdaptiveInteractionController, Gains, Phase
from adaptive_interaction.control.laws import LOG_CHOLESKY_TRUST
from adaptive_interaction.control.mixing import BLOCKS
from adaptive_interaction.control.safeguards import Safeguards
from adaptive_interaction.dynamics.log_cholesky_bodies import (
    PULLBACK_MATRIX,
    QUADRATIC_FORMS,
    BodyBatch,
)
from adaptive_interaction.dynamics.regressor import Regressor
from adaptive_interaction.robot import Robot
from adaptive_interaction.simulation.build import (
    build_controller,
    build_plant,
    build_tracker,
    task_start_configuration,
)
from adaptive_interaction.simulation.run import _Run

#: The targets (ratio to one regressor call) of the rows measured here.
TARGETS = {
    "regressor": 2.5,
    "step free": 3.5,
    "step log-Cholesky": 8.0,
    "step contact": 2.2,
    "step safeguarded": 5.0,
}

DT = 1e-3  # [s] the control period of the steps


@dataclass
class Floors:
    """The inlined sequences on one robot and state, and the library's calls."""

    regressor: Callable[[], np.ndarray]
    step_free: Callable[[], np.ndarray]
    step_log_cholesky: Callable[[], np.ndarray]
    step_contact: Callable[[], np.ndarray]
    step_safeguarded: Callable[[], np.ndarray]
    library: dict[str, Callable[[], object]]
    floor: Callable[[], object]


def build(robot: Robot, seed: int = 0) -> Floors:
    """The floors of ``robot`` at the benchmarks' state (``harness._state``)."""
    q, dq, q_d, dq_d, ddq_d = harness._state(robot, seed)
    regressor = Regressor(robot)
    free = AdaptiveInteractionController(regressor, gains=Gains(), phase=Phase.FREE)
    # The harness's slow adaptation for this row (with K_π = 1, θ overflows within a few
    # thousand steps of one frozen state; see harness.scene_cases).
    consistent = AdaptiveInteractionController(
        regressor, gains=Gains(k_pi=1e6), phase=Phase.FREE, parametrization="log-cholesky"
    )
    contact = AdaptiveInteractionController(regressor, gains=Gains(), phase=Phase.CONTACT)
    guarded = AdaptiveInteractionController(
        regressor, gains=Gains(), phase=Phase.FREE, safeguards=every_safeguard(regressor)
    )
    free.step(q, dq, q_d, dq_d, ddq_d, DT)  # builds the mixing map for DT
    consistent.step(q, dq, q_d, dq_d, ddq_d, DT)
    contact.step(q, dq, q_d, dq_d, ddq_d, DT)
    guarded.step(q, dq, q_d, dq_d, ddq_d, DT)
    model, data = robot.model, robot.model.createData()
    Y = np.zeros((robot.nv, regressor.n_params))
    library = {
        "regressor": lambda: regressor(q, dq, dq_d, ddq_d, out=Y),
        "step free": lambda: free.step(q, dq, q_d, dq_d, ddq_d, DT),
        "step log-Cholesky": lambda: consistent.step(q, dq, q_d, dq_d, ddq_d, DT),
        "step contact": lambda: contact.step(q, dq, q_d, dq_d, ddq_d, DT),
        "step safeguarded": lambda: guarded.step(q, dq, q_d, dq_d, ddq_d, DT),
    }
    return Floors(
        regressor=regressor_floor(regressor, q, dq, dq_d, ddq_d),
        step_free=free_floor(free, q, dq, q_d, dq_d, ddq_d),
        step_log_cholesky=log_cholesky_floor(consistent, q, dq, q_d, dq_d, ddq_d),
        step_contact=contact_floor(contact, q, dq, q_d, dq_d, ddq_d),
        step_safeguarded=free_floor(guarded, q, dq, q_d, dq_d, ddq_d, safeguarded=True),
        library=library,
        floor=lambda: pin.computeJointTorqueRegressor(model, data, q, dq, ddq_d),
    )


def every_safeguard(regressor: Regressor) -> Safeguards:
    """The harness's safeguarded case: the recommended box and force ball, leakage, and a
    torque limit this state does not reach (a saturated step also recomputes the torque)."""
    recommended = Safeguards.recommended(regressor, leakage=1e-3, torque_limits=False)
    return dataclasses.replace(recommended, torque_limit=1e4)


def _diagonal(flat: np.ndarray, start: int, count: int, stride: int) -> np.ndarray:
    """The strided view of ``count`` diagonal entries of a flattened block."""
    return flat[start : start + count * stride : stride]


def regressor_floor(
    regressor: Regressor, q: np.ndarray, dq: np.ndarray, dq_r: np.ndarray, ddq_r: np.ndarray
) -> Callable[[], np.ndarray]:
    """``Y`` (eq. 2): one finite test of the inputs, the halves in one product, the two
    polarised regressor calls subtracted into ``Y``, the friction diagonals."""
    nv, layout = regressor.model.nv, regressor._layout
    n = layout.n_inertial
    Y = np.zeros((nv, regressor.n_params))
    stacked, halves = np.zeros(regressor.model.nq + 3 * nv), np.zeros(2 * nv)
    half_sum, half_difference = halves[:nv], halves[nv:]
    halving = regressor._halving
    models = regressor._model_sum, regressor._data_sum
    others = regressor._model_difference, regressor._data_difference
    zero, inertial, flat = np.zeros(nv), Y[:, :n], Y.reshape(-1)
    stride = regressor.n_params + 1
    viscous = (
        _diagonal(flat, layout.viscous_offset, nv, stride) if layout.viscous_friction else None
    )
    armature = _diagonal(flat, layout.armature_offset, nv, stride) if layout.armature else None
    coulomb = (
        _diagonal(flat, layout.coulomb_offset, nv, stride) if layout.coulomb_friction else None
    )
    inverse_scale = 1.0 / np.broadcast_to(layout.coulomb_velocity, (nv,))
    dot, concatenate, subtract, tanh = np.dot, np.concatenate, np.subtract, np.tanh
    jtr = pin.computeJointTorqueRegressor

    def run() -> np.ndarray:
        concatenate((q, dq, dq_r, ddq_r), out=stacked)
        if not math.isfinite(stacked.dot(stacked)):
            raise ValueError("non-finite input")
        dot(halving, stacked, out=halves)
        subtract(
            jtr(*models, q, half_sum, ddq_r), jtr(*others, q, half_difference, zero), out=inertial
        )
        if viscous is not None:
            viscous[...] = dq_r
        if armature is not None:
            armature[...] = ddq_r
        if coulomb is not None:
            tanh(dq_r * inverse_scale, out=coulomb)
        return Y

    return run


def free_floor(
    ctrl: AdaptiveInteractionController,
    q: np.ndarray,
    dq: np.ndarray,
    q_d: np.ndarray,
    dq_d: np.ndarray,
    ddq_d: np.ndarray,
    safeguarded: bool = False,
) -> Callable[[], np.ndarray]:
    """Laws (7)–(8) in the free phase: the mixing product, ``Y_aᵀ`` (two regressor calls,
    the friction diagonals, ``S J``), ``Δπ̂_a = K⁻¹ Y_aᵀ σ dt``, ``τ = Y_a π̂_a⁺`` (the last
    row of ``Y_aᵀ`` is ``K_D σ``), one finite test of ``τ``, the commit. ``safeguarded``
    (the controller's :func:`every_safeguard`): leakage on ``Δπ̂_a``, the box on ``π̂⁺``,
    the ball on ``ĥ_f⁺`` and the torque limit's test, in the library's order."""
    regressor, mixing = ctrl.regressor, ctrl._mixing
    nv, p, layout = ctrl.nv, ctrl.n_params, regressor._layout
    n, n_a = layout.n_inertial, len(ctrl._estimate.current)
    # As the controller lays them out: Y_aᵀ's rows, then the mixing map's outputs, whose
    # first block (K_D σ) is Y_aᵀ's last row (it multiplies the trailing 1 of π̂_a).
    buffer = ctrl._buffers.Y_aT.base.copy()
    Y_aT, w = buffer[:n_a], buffer[n_a - 1 :].reshape(-1)
    z, matrix = np.zeros(5 * nv), mixing.matrix
    blocks = {name: w[i * nv : (i + 1) * nv] for i, name in enumerate(BLOCKS)}
    sigma_dt, dq_r, ddq_r = blocks["sigma_dt"], blocks["dq_r"], blocks["ddq_r"]
    half_sum, half_difference = blocks["half_sum"], blocks["half_difference"]
    inertial, flat, stride = Y_aT[:n], Y_aT.reshape(-1), nv + 1
    viscous = (
        _diagonal(flat, layout.viscous_offset * nv, nv, stride) if layout.viscous_friction else None
    )
    coulomb = (
        _diagonal(flat, layout.coulomb_offset * nv, nv, stride) if layout.coulomb_friction else None
    )
    inverse_scale = 1.0 / np.broadcast_to(layout.coulomb_velocity, (nv,))
    rows = ctrl._selection.rows
    JS_rows = Y_aT[p:-1]
    sum_t = regressor._data_sum.jointTorqueRegressor.T
    difference_t = regressor._data_difference.jointTorqueRegressor.T
    models = regressor._model_sum, regressor._data_sum
    others = regressor._model_difference, regressor._data_difference
    zero = np.zeros(nv)
    current = ctrl._estimate.current.copy()
    proposed, gradient = np.zeros_like(current), np.zeros_like(current)
    scale = ctrl._period.gain._scale_free
    assert scale is not None, "the floor is written for a diagonal K_π (Gains' default)"
    tau = np.zeros(nv)
    model, data, tip = ctrl.model, ctrl.model.createData(), ctrl.robot.tip_frame_id
    jtr, jacobian, frame = (
        pin.computeJointTorqueRegressor,
        pin.computeFrameJacobian,
        pin.LOCAL_WORLD_ALIGNED,
    )
    concatenate, subtract, multiply, add, tanh = (
        np.concatenate,
        np.subtract,
        np.multiply,
        np.add,
        np.tanh,
    )

    maximum, minimum = np.maximum, np.minimum
    guard = ctrl.safeguards
    if safeguarded:  # the views and constants the limits hold, made once as they are
        rate_dt, initial = guard.leakage * DT, ctrl._limits.initial_estimates
        leak, moved, moved_parameters = np.zeros(n_a - 1), gradient[:-1], proposed[:p]
        current_estimates = current[:-1]
        lower, upper = np.asarray(guard.parameter_lower), np.asarray(guard.parameter_upper)
        forces = [name for name in ctrl.wrench if name.startswith("f")]
        assert ctrl.wrench == tuple(forces), "the floor's ball: the estimate is forces only"
        force, bound = proposed[p : p + len(forces)], float(guard.max_force)
        torque_limits = np.broadcast_to(guard.torque_limit, (nv,)).tolist()

    def run() -> np.ndarray:
        concatenate((q_d, dq_d, q, dq, ddq_d), out=z)
        matrix.dot(z, out=w)
        jtr(*models, q, half_sum, ddq_r)
        jtr(*others, q, half_difference, zero)
        subtract(sum_t, difference_t, out=inertial)
        if viscous is not None:
            viscous[...] = dq_r
        if coulomb is not None:
            tanh(dq_r * inverse_scale, out=coulomb)
        JS_rows[...] = jacobian(model, data, q, tip, frame)[rows]
        Y_aT.dot(sigma_dt, out=gradient)
        multiply(gradient, scale, out=gradient)
        if safeguarded:
            subtract(current_estimates, initial, out=leak)
            multiply(leak, rate_dt, out=leak)
            subtract(moved, leak, out=moved)
        add(current, gradient, out=proposed)
        if safeguarded:
            maximum(moved_parameters, lower, out=moved_parameters)
            minimum(moved_parameters, upper, out=moved_parameters)
            norm = math.sqrt(float(force.dot(force)))
            if norm > bound:
                force[...] = force * (bound / norm)
        proposed.dot(Y_aT, out=tau)
        if safeguarded and any(
            abs(v) > limit for v, limit in zip(tau.tolist(), torque_limits, strict=True)
        ):
            raise ValueError("saturated: the floor covers steps within the torque limit")
        if not math.isfinite(tau.dot(tau)):
            raise ValueError("non-finite torque")
        current[...] = proposed
        return tau

    return run


def log_cholesky_floor(
    ctrl: AdaptiveInteractionController,
    q: np.ndarray,
    dq: np.ndarray,
    q_d: np.ndarray,
    dq_d: np.ndarray,
    ddq_d: np.ndarray,
) -> Callable[[], np.ndarray]:
    """Law (8) in log-Cholesky coordinates in the free phase: the free floor's ``Y_aᵀ`` and
    ``g = Y_aᵀ σ dt``, then the pullback ``(∂π/∂θ)ᵀ g`` at ``θ`` (``g ⊗ u`` on the
    exponentials ``u`` kept from the last ``π(θ)``, one (100, 9) product, ``∂/∂α = 2 g·π``,
    the friction entries' ``g π``), ``Δθ = K_θ⁻¹`` times it, the trust region, ``θ⁺``,
    ``π(θ⁺)`` (exponentials, ``u ⊗ u``, one (100, 10) product, the friction entries) into
    ``π̂⁺``, ``ĥ⁺ = ĥ + K_h⁻¹ g_h``, ``τ = Y_a π̂_a⁺``, one finite test of ``τ`` (which also
    catches an overflow of ``π(θ⁺)``: an infinite or NaN entry of ``π̂⁺`` makes every entry
    of ``τ`` non-finite, so the library's hold of ``θ`` there is not covered), the commit
    (two buffer swaps, as the library's). The per-body buffers are a fresh
    :class:`~adaptive_interaction.dynamics.log_cholesky_bodies.BodyBatch`'s, laid out as the
    controller's map holds its own, not a copy of those: a copied buffer no longer views the
    others (``copy.deepcopy`` of the map leaves ``u`` and ``V`` detached from where
    ``exp`` writes, so that map returns ``π`` of the ``θ`` it was copied at)."""
    law = ctrl._consistent
    assert law is not None, "the floor is written for parametrization='log-cholesky'"
    assert not ctrl._limits.limits, "the floor is written without safeguards"
    assert math.isinf(law._relinearization), "the floor is written for a fixed K_θ"
    assert law._loaded, "the controller's last step committed (π(θ) and its u are kept)"
    regressor, mixing, chart = ctrl.regressor, ctrl._mixing, law.map
    nv, p, layout = ctrl.nv, ctrl.n_params, regressor._layout
    n, n_a = layout.n_inertial, len(ctrl._estimate.current)
    # Y_aᵀ, the mixing map's outputs and the regressor's views, as in free_floor.
    buffer = ctrl._buffers.Y_aT.base.copy()
    Y_aT, w = buffer[:n_a], buffer[n_a - 1 :].reshape(-1)
    z, matrix = np.zeros(5 * nv), mixing.matrix
    blocks = {name: w[i * nv : (i + 1) * nv] for i, name in enumerate(BLOCKS)}
    sigma_dt, dq_r, ddq_r = blocks["sigma_dt"], blocks["dq_r"], blocks["ddq_r"]
    half_sum, half_difference = blocks["half_sum"], blocks["half_difference"]
    inertial, flat, stride = Y_aT[:n], Y_aT.reshape(-1), nv + 1
    viscous = (
        _diagonal(flat, layout.viscous_offset * nv, nv, stride) if layout.viscous_friction else None
    )
    armature = _diagonal(flat, layout.armature_offset * nv, nv, stride) if layout.armature else None
    coulomb = (
        _diagonal(flat, layout.coulomb_offset * nv, nv, stride) if layout.coulomb_friction else None
    )
    inverse_scale = 1.0 / np.broadcast_to(layout.coulomb_velocity, (nv,))
    rows = ctrl._selection.rows
    JS_rows = Y_aT[p:-1]
    sum_t = regressor._data_sum.jointTorqueRegressor.T
    difference_t = regressor._data_difference.jointTorqueRegressor.T
    models = regressor._model_sum, regressor._data_sum
    others = regressor._model_difference, regressor._data_difference
    zero = np.zeros(nv)
    model, data, tip = ctrl.model, ctrl.model.createData(), ctrl.robot.tip_frame_id
    # The estimates: π̂_a = [π(θ); ĥ; 1] (current π̂ is π(θ), bit for bit: the library copies
    # π(θ⁺) into π̂⁺), θ, and their spares for the swaps; ĥ's gain as the free step's.
    current, proposed = ctrl._estimate.current.copy(), np.zeros(n_a)
    proposed[-1] = 1.0
    theta, theta_next = law.theta.copy(), np.zeros(p)
    gradient, pullback, step, magnitudes = np.zeros(n_a), np.zeros(p), np.zeros(p), np.zeros(p)
    scale = ctrl._period.gain._scale_free
    assert scale is not None, "the floor is written for a diagonal K_π (Gains' default)"
    gain_rest, gradient_rest = scale[p:], gradient[p:]
    gradient_bodies = gradient[:n].reshape(-1, 10)
    gain_theta, trust = law._gain, LOG_CHOLESKY_TRUST
    # Per body (see log_cholesky_bodies): V, E = e^α V (u = E[:10], ∂u/∂θ_b[1:] = E[7:]).
    bodies = BodyBatch(chart.n_bodies)
    v, v_st, v_exp_d, exp_alpha, e = (
        bodies._v,
        bodies._v_st,
        bodies._v_exp_d,
        bodies._exp_alpha,
        bodies._e,
    )
    du, u_top, u_left, u_right = bodies._du, bodies._u_top, bodies._u_left, bodies._u_right[:, 0]
    outer_u, outer_u_flat = bodies._outer_u, bodies._outer_u_flat
    outer_g, outer_g_flat = bodies._outer_g, bodies._outer_g_flat
    combined_du, product = bodies._combined_du, bodies._product
    quadratic, pulled = QUADRATIC_FORMS, PULLBACK_MATRIX
    pull_bodies = pullback[:n].reshape(-1, 10)
    pull_d, pull_alpha = pull_bodies[:, 1:], pull_bodies[:, 0]
    gradient_left = gradient_bodies[:, :, None]
    held = chart._held
    entries = chart._entries
    log_runs, clip_runs, free_runs = entries.log_runs, entries.clip_runs, entries.free_runs
    identity_runs = entries.identity_runs

    def side(estimate: np.ndarray, coordinates: np.ndarray) -> tuple:
        """One buffer of ``π̂_a`` and one of ``θ``, with the views the step reads: ``π``'s
        bodies, its log, clip and free runs, ``[ĥ; 1]``; ``θ``'s bodies' ``d``, ``(s, t)``
        and ``α``, its log, clip and free runs."""
        T = coordinates[:n].reshape(-1, 10)
        return (
            estimate,
            estimate[:n].reshape(-1, 10),
            *([estimate[r] for r in runs] for runs in (log_runs, clip_runs, free_runs)),
            estimate[p:],
            coordinates,
            T[:, 1:4],
            T[:, 4:],
            T[:, :1],
            *([coordinates[r] for r in runs] for runs in (log_runs, clip_runs, free_runs)),
        )

    # The current side and the spare one, swapped at the commit (as the library swaps).
    state = [side(current, theta), side(proposed, theta_next)]
    pull_log = [(gradient[r], pullback[r]) for r in log_runs]
    pull_identity = [(gradient[r], pullback[r]) for r in identity_runs]
    bodies._load(theta)  # u of π(θ), as the controller's map holds it after its commit
    tau = np.zeros(nv)
    jtr, jacobian, frame = (
        pin.computeJointTorqueRegressor,
        pin.computeFrameJacobian,
        pin.LOCAL_WORLD_ALIGNED,
    )
    concatenate, subtract, multiply, add, tanh, exp, maximum, matmul, reduce = (
        np.concatenate,
        np.subtract,
        np.multiply,
        np.add,
        np.tanh,
        np.exp,
        np.maximum,
        np.matmul,
        np.add.reduce,
    )
    absolute = np.abs

    def run() -> np.ndarray:
        now, following = state
        _, pi_bodies, pi_log, _, _, now_rest, th, *_ = now
        then, then_bodies, then_log, then_clip, then_free, then_rest, th_next, *ahead = following
        concatenate((q_d, dq_d, q, dq, ddq_d), out=z)
        matrix.dot(z, out=w)
        jtr(*models, q, half_sum, ddq_r)
        jtr(*others, q, half_difference, zero)
        subtract(sum_t, difference_t, out=inertial)
        if viscous is not None:
            viscous[...] = dq_r
        if armature is not None:
            armature[...] = ddq_r
        if coulomb is not None:
            tanh(dq_r * inverse_scale, out=coulomb)
        JS_rows[...] = jacobian(model, data, q, tip, frame)[rows]
        Y_aT.dot(sigma_dt, out=gradient)
        # (∂π/∂θ)ᵀ g at θ, on u and ∂u/∂θ kept from π(θ)
        multiply(gradient_left, u_top, out=outer_g)
        matmul(outer_g_flat, pulled, out=combined_du)
        multiply(combined_du, du, out=pull_d)
        multiply(gradient_bodies, pi_bodies, out=product)
        reduce(product, axis=1, out=pull_alpha)
        multiply(pull_alpha, 2.0, out=pull_alpha)
        if held is not None:
            pullback[held] = 0.0
        for (g, pulled_run), pi_run in zip(pull_log, pi_log, strict=True):
            multiply(g, pi_run, out=pulled_run)
        for g, pulled_run in pull_identity:
            pulled_run[...] = g
        gain_theta.dot(pullback, out=step)
        largest = float(absolute(step, out=magnitudes).max())
        if largest > trust:
            multiply(step, trust / largest, out=step)
        add(th, step, out=th_next)
        # π(θ⁺) into π̂⁺
        d_next, st_next, alpha_next, log_next, clip_next, free_next = ahead
        exp(d_next, out=v_exp_d)
        v_st[...] = st_next
        exp(alpha_next, out=exp_alpha)
        multiply(v, exp_alpha, out=e)
        multiply(u_left, u_right, out=outer_u)
        matmul(outer_u_flat, quadratic, out=then_bodies)
        if held is not None:
            then[held] = 0.0
        for source, target in zip(log_next, then_log, strict=True):
            exp(source, out=target)
        for source, target in zip(clip_next, then_clip, strict=True):
            maximum(source, 0.0, out=target)
        for source, target in zip(free_next, then_free, strict=True):
            target[...] = source
        multiply(gradient_rest, gain_rest, out=then_rest)  # ĥ⁺ = ĥ + K_h⁻¹ g_h (and the 1)
        add(now_rest, then_rest, out=then_rest)
        then.dot(Y_aT, out=tau)
        if not math.isfinite(tau.dot(tau)):
            raise ValueError("non-finite torque")
        state.reverse()  # the commit: π̂_a⁺ and θ⁺ become current
        return tau

    def estimates() -> tuple[np.ndarray, np.ndarray]:
        """The floor's current ``π̂_a = [π̂; ĥ; 1]`` and ``θ`` (its buffers, not copies)."""
        return state[0][0], state[0][6]

    run.estimates = estimates  # type: ignore[attr-defined]  # (read by the tests, not timed)
    return run


def contact_floor(
    ctrl: AdaptiveInteractionController,
    q: np.ndarray,
    dq: np.ndarray,
    q_d: np.ndarray,
    dq_d: np.ndarray,
    ddq_d: np.ndarray,
) -> Callable[[], np.ndarray]:
    """Laws (14)–(15): the mixing product, ``ĥ⁺ = ĥ + K_h⁻¹ S J σ dt`` (the gain folded into
    ``σ_h``), ``τ = Y π̂ + K_D σ + F̂ q̇_r + Jᵀ Sᵀ ĥ⁺`` (two RNEA passes on the models holding
    ``π̂``), one finite test of ``τ``, the commit."""
    mixing, frozen = ctrl._mixing, ctrl._frozen
    nv = ctrl.nv
    w, z, matrix = mixing.out.copy(), np.zeros(5 * nv), mixing.matrix
    blocks = {name: w[i * nv : (i + 1) * nv] for i, name in enumerate(BLOCKS)}
    sigma_wrench, ddq_r = blocks["sigma_wrench"], blocks["ddq_r"]
    half_sum, half_difference = blocks["half_sum"], blocks["half_difference"]
    damping, dq_r = blocks["damping_id"], blocks["dq_r"]
    rows = ctrl._selection.rows
    h = ctrl._estimate.wrench.copy()
    h_next, product, tau = np.zeros_like(h), np.zeros(nv), np.zeros(nv)
    models = frozen._sum, frozen._sum_data
    others = frozen._difference, frozen._difference_data
    coulomb = ctrl.regressor.coulomb_friction
    inverse_scale = 1.0 / np.broadcast_to(ctrl.regressor.coulomb_velocity, (nv,))
    friction, friction_term = frozen._sum.friction, np.zeros(nv)
    zero = np.zeros(nv)
    model, data, tip = ctrl.model, ctrl.model.createData(), ctrl.robot.tip_frame_id
    rnea, jacobian, frame = pin.rnea, pin.computeFrameJacobian, pin.LOCAL_WORLD_ALIGNED
    concatenate, subtract, add, multiply, tanh = (
        np.concatenate,
        np.subtract,
        np.add,
        np.multiply,
        np.tanh,
    )

    def run() -> np.ndarray:
        concatenate((q_d, dq_d, q, dq, ddq_d), out=z)
        matrix.dot(z, out=w)
        JS = jacobian(model, data, q, tip, frame)[rows]
        add(h, JS.dot(sigma_wrench), out=h_next)
        subtract(
            rnea(*models, q, half_sum, ddq_r), rnea(*others, q, half_difference, zero), out=tau
        )
        add(tau, damping, out=tau)
        if coulomb:
            tanh(dq_r * inverse_scale, out=friction_term)
            multiply(friction_term, friction, out=friction_term)
            add(tau, friction_term, out=tau)
        h_next.dot(JS, out=product)
        add(tau, product, out=tau)
        if not math.isfinite(tau.dot(tau)):
            raise ValueError("non-finite torque")
        h[...] = h_next
        return tau

    return run


def measure(robot_name: str, repeats: int) -> list[tuple[str, float, float, float]]:
    """Median µs of the floor call, then per row: library and floor medians [µs], floor's
    ratio. Every case is timed in batches of 10 after a warm-up (``harness.measure``)."""
    robot = harness.scene_robot(robot_name)
    floors = build(robot)
    inlined = {
        "regressor": floors.regressor,
        "step free": floors.step_free,
        "step log-Cholesky": floors.step_log_cholesky,
        "step contact": floors.step_contact,
        "step safeguarded": floors.step_safeguarded,
    }
    base = float(np.median(harness.measure(floors.floor, repeats)))
    rows = []
    for row, function in inlined.items():
        library = float(np.median(harness.measure(floors.library[row], repeats)))
        floor = float(np.median(harness.measure(function, repeats)))
        rows.append((row, library, floor, base))
    return rows


def added_parts(robot: Robot, seed: int = 0) -> dict[str, Callable[[], object]]:
    """What the log-Cholesky and the safeguarded steps add to the free step, each part the
    library's own call on its own buffers, timed alone (a breakdown; those rows' inlined
    floors are in the table)."""
    from adaptive_interaction.control.safeguards import Safeguards

    q, dq, q_d, dq_d, ddq_d = harness._state(robot, seed)
    regressor = Regressor(robot)
    gains = Gains(k_pi=1e6)  # the harness's slow adaptation (see harness.scene_cases)
    consistent = AdaptiveInteractionController(
        regressor, gains=gains, phase=Phase.FREE, parametrization="log-cholesky"
    )
    consistent.step(q, dq, q_d, dq_d, ddq_d, DT)
    law, p = consistent._consistent, regressor.n_params
    assert law is not None
    gradient, pullback, step = np.full(p, 1e-9), np.zeros(p), np.zeros(p)
    theta, parameters, out = law.theta.copy(), law._theta_parameters.copy(), np.zeros(p)
    guard = dataclasses.replace(
        Safeguards.recommended(regressor, leakage=1e-3, torque_limits=False), torque_limit=1e4
    )
    guarded = AdaptiveInteractionController(
        regressor, gains=gains, phase=Phase.FREE, safeguards=guard
    )
    tau = guarded.step(q, dq, q_d, dq_d, ddq_d, DT)  # the torque the step returned
    free_law, limits = guarded._laws[Phase.FREE], guarded._limits
    sigma = guarded._mixing.sigma

    def safeguards() -> None:
        free_law._limit(sigma, DT)
        limits.exceeds(tau)

    return {
        "log-Cholesky: pullback at θ (exponentials kept)": lambda: law.map.write_pullback(
            theta, gradient, pullback, parameters, True
        ),
        "log-Cholesky: K_θ⁻¹ product": lambda: law._gain.dot(pullback, out=step),
        "log-Cholesky: π(θ⁺)": lambda: law.map.write_parameters(theta, out),
        "safeguards: restrain, project, torque check": safeguards,
    }


def plant_floor(plant: object, tau: np.ndarray, dt: float) -> Callable[[], np.ndarray]:
    """The built-in plant's RK4 step (one substep, a frictionless plane, no Coulomb
    friction: the paper's plant) inlined on its own buffers: per stage the state, the joint
    damping, one Jacobian call (which also places the tip), the depth in Python floats, the
    contact torque ``Jᵀ h`` while inside, one ``aba``; then the weighted slopes. Returns
    the new ``[q; q̇]`` from the plant's current state, which it does not change."""
    model, data = plant.model, plant.model.createData()  # type: ignore[attr-defined]
    frame, contact = plant._frame, plant.contact  # type: ignore[attr-defined]
    nv = model.nv
    stages = np.zeros((4, 3 * nv))
    states, slopes = [row[: 2 * nv] for row in stages], stages[:, nv:]
    parts = [(row[:nv], row[nv : 2 * nv], row[2 * nv :]) for row in stages]
    weights, total, torque, wrench = (
        np.array([1.0, 2.0, 2.0, 1.0]),
        np.zeros(nv),
        np.zeros(nv),
        np.zeros(6),
    )
    tip = data.oMf[frame].translation
    n0, n1, n2, p0, p1, p2 = contact._plane
    normal, stiffness, damping = contact.normal, contact.stiffness, model.damping
    h, world = dt, pin.LOCAL_WORLD_ALIGNED
    jacobian, aba, multiply, subtract = pin.computeFrameJacobian, pin.aba, np.multiply, np.subtract
    start = (plant.q, plant.dq)  # type: ignore[attr-defined]

    def run() -> np.ndarray:
        state = np.concatenate(start)
        states[0][...] = state
        for i, c in enumerate((0.0, 0.5 * h, 0.5 * h, h)):
            if i:
                multiply(slopes[i - 1], c, out=states[i])
                states[i] += state
            q, v, a = parts[i]
            multiply(damping, v, out=total)
            subtract(tau, total, out=total)
            J = jacobian(model, data, q, frame, world)
            x0, x1, x2 = tip.tolist()
            depth = float(n0 * (x0 - p0) + n1 * (x1 - p1) + n2 * (x2 - p2))
            if depth > 0.0:
                multiply(normal, stiffness * depth, out=wrench[:3])
                wrench.dot(J, out=torque)
                subtract(total, torque, out=total)
            a[...] = aba(model, data, q, v, total)
        return state + (h / 6.0) * (weights @ slopes)

    return run


def millisecond_parts(name: str = "paper", steps: int = 2500) -> dict[str, Callable[[], object]]:
    """The parts of one simulated millisecond of scenario ``name`` at the state its run
    reaches after ``steps`` control steps (in contact on ``paper``): the plant's Pinocchio
    calls alone (RK4: four stages of one Jacobian and one ``aba``), the library's plant step,
    the closed-form IK, and the contact step's floor. (The library's two-joint plant
    integrates in Python floats, :class:`~adaptive_interaction.simulation.integrators.
    TwoJointRK4`: it is below this NumPy floor.)"""
    scenario = scenarios.get(name)
    ctrl, tracker = build_controller(scenario), build_tracker(scenario)
    run = _Run(scenario, ctrl, tracker, task_start_configuration(scenario, tracker),
               build_plant(scenario))  # fmt: skip
    for k in range(steps):
        run.step(k, None)
    plant, dt = run.plant, scenario.dt
    q, dq = plant.q.copy(), plant.dq.copy()
    command = run.schedule.reference(steps, run.t, dt, ctrl.h_hat, ctrl.h_hat_rate)
    if command.phase is not None:
        ctrl.phase = command.phase
    q_d, dq_d, ddq_d = command[:3]
    tau = ctrl.step(q, dq, q_d, dq_d, ddq_d, dt).copy()
    model, data, frame = plant.model, plant.model.createData(), plant._frame
    jacobian, aba, world = pin.computeFrameJacobian, pin.aba, pin.LOCAL_WORLD_ALIGNED

    def plant_calls() -> None:
        for _ in range(4):
            jacobian(model, data, q, frame, world)
            aba(model, data, q, dq, tau)

    def plant_step() -> None:
        plant.reset(q, dq)
        plant.step(tau, dt)

    def plant_step_alone() -> None:  # the state set without reset's checks
        plant.q, plant.dq = q, dq
        plant.step(tau, dt)

    plant.reset(q, dq)

    task = run.schedule.task
    position, velocity, acceleration = task.path.sample(run.t - task.start_time)
    return {
        "plant: 4 × (Jacobian + aba) alone": plant_calls,
        "plant step (library, RK4)": plant_step,
        "plant step (library, without its reset)": plant_step_alone,
        "plant step floor (RK4 inlined)": plant_floor(plant, tau, dt),
        "IK (closed form, library)": lambda: tracker.track(position, velocity, acceleration, dt),
        "contact step floor": contact_floor(ctrl, q, dq, q_d, dq_d, ddq_d),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="*", default=["panda", "xarm7"])
    parser.add_argument("--runs", type=int, default=9, help="runs per robot (median of runs)")
    parser.add_argument("--repeats", type=int, default=300, help="batches per case and run")
    parser.add_argument("--no-millisecond", action="store_true", help="skip the paper's ms")
    args = parser.parse_args(argv)
    print(
        f"{'robot':8s} {'row':17s} {'library':>18s} {'floor':>18s} {'lib/floor':>9s} {'target':>8s}"
    )
    for name in args.robots:
        measured = [measure(name, args.repeats) for _ in range(args.runs)]
        assert [r[0] for r in measured[0]] == list(TARGETS), "rows in TARGETS' order"
        runs = np.array([[r[1:] for r in rows] for rows in measured])
        for i, row in enumerate(TARGETS):
            library, floor, base = (np.median(runs[:, i, j]) for j in range(3))
            lib_ratio = np.median(runs[:, i, 0] / runs[:, i, 2])
            floor_ratio = np.median(runs[:, i, 1] / runs[:, i, 2])
            over_floor = np.median(runs[:, i, 0] / runs[:, i, 1])
            verdict = "below" if floor_ratio <= TARGETS[row] else "ABOVE"
            print(
                f"{name:8s} {row:17s} {library:7.2f} µs {lib_ratio:5.2f}× "
                f"{floor:7.2f} µs {floor_ratio:5.2f}× {over_floor:8.2f}× "
                f"{TARGETS[row]:6.1f}×  floor {verdict} target"
                f"  (one regressor call {base:.2f} µs)"
            )
    for name in args.robots:
        print_added(name, args.runs, args.repeats)
    if not args.no_millisecond:
        print_millisecond(args.runs, args.repeats)
    return 0


def print_added(name: str, runs: int, repeats: int) -> None:
    """The parts the log-Cholesky and safeguarded steps add, as ratios to the regressor."""
    robot = harness.scene_robot(name)
    base_floor = build(robot).floor
    parts = added_parts(robot)
    ratios: dict[str, list[float]] = {part: [] for part in parts}
    for _ in range(runs):
        base = float(np.median(harness.measure(base_floor, repeats)))
        for part, function in parts.items():
            ratios[part].append(float(np.median(harness.measure(function, repeats))) / base)
    print(f"\n{name}: what the log-Cholesky (target 8×) and safeguarded (5×) steps add")
    for part, values in ratios.items():
        print(f"  {part:48s} {np.median(values):5.2f}×")
    lc = sum(np.median(v) for p, v in ratios.items() if p.startswith("log-Cholesky"))
    print(f"  {'log-Cholesky parts together':48s} {lc:5.2f}× (the library's calls)")


def print_millisecond(runs: int, repeats: int) -> None:
    """The parts of a simulated millisecond of ``paper`` against 25× real time (40 µs)."""
    parts = millisecond_parts()
    medians = {
        part: float(np.median([np.median(harness.measure(f, repeats)) for _ in range(runs)]))
        for part, f in parts.items()
    }
    print("\none simulated millisecond of paper (25× real time leaves 40 µs for all of it):")
    for part, median in medians.items():
        print(f"  {part:40s} {median:7.2f} µs")
    # The library's two-joint plant steps in Python floats, below the NumPy floor: the
    # smaller of the two is the plant's part of the bound.
    plants = ("plant step (library, without its reset)", "plant step floor (RK4 inlined)")
    bound = min(medians[p] for p in plants)
    bound += medians["IK (closed form, library)"] + medians["contact step floor"]
    print(
        f"  {'plant, IK and contact floors together':40s} {bound:7.2f} µs = at most "
        f"{1000.0 / bound:.1f}× real time, before the force loop, the path, the log and the loop"
    )


if __name__ == "__main__":
    sys.exit(main())
