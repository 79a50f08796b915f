"""Generalized-momentum observer (MomentumObserver): residual (O1), wrench (O2)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

import adaptive_interaction as ai
from adaptive_interaction.estimation.observer import MomentumObserver
from adaptive_interaction.simulation import PinocchioPlant as Plant
from adaptive_interaction.simulation import build_tracker

DT = 1e-3
GAIN = 50.0


@pytest.fixture(scope="module")
def paper_robot() -> ai.Robot:
    return ai.load_robot("paper_2dof")


@pytest.fixture(scope="module")
def panda() -> ai.Robot:
    return ai.load_robot("panda")


@pytest.fixture(scope="module")
def kinova() -> ai.Robot:
    return ai.load_robot("kinova")


def tau_ext_and_phi(model: pin.Model, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """``φ = Cᵀ q̇ − g − F q̇`` written out with Pinocchio (no Coulomb term)."""
    data = model.createData()
    C = pin.computeCoriolisMatrix(model, data, q, dq)
    return C.T @ dq - pin.computeGeneralizedGravity(model, data, q) - model.damping * dq


# ---------------------------------------------------------------------- discrete filter
@pytest.mark.parametrize("name", ["paper_2dof", "panda", "kinova"])
def test_static_response_is_the_tustin_filter(name: str) -> None:
    """Arm held still by the environment: ``r`` is the first-order filter of ``τ_ext``.

    With ``q`` fixed and ``q̇ = 0``, ``u = g + Jᵀ h`` is balanced by ``τ_ext = −Jᵀ h``, and
    the trapezoidal/Tustin recurrence gives exactly ``r_k = τ_ext (1 − a^k)`` with
    ``a = (1 − K dt/2)/(1 + K dt/2)``. Against the continuous ``1 − exp(−K t)``: with
    ``x = K dt``, ``e^{−x} − a = x³/12 + O(x⁴)``, so ``|a^k − e^{−kx}| ≈ k x³/12 · e^{−kx}``,
    whose maximum over ``k`` is ``x²/(12 e)`` (1.1e-4 at x = 0.06): the bound below, with
    1 % margin for the ``O(x)`` remainder.
    """
    robot = ai.load_robot(name)
    model = robot.model
    nv = robot.nv
    q = pin.integrate(model, robot.reference_posture, np.linspace(0.3, -0.4, nv) + 0.2 * (nv > 2))
    gain = np.linspace(20.0, 60.0, nv)  # a diagonal K_O: one time constant per joint
    observer = MomentumObserver(robot, gain=gain)
    data = model.createData()
    J = pin.computeFrameJacobian(model, data, q, robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED)
    h = np.zeros(6)
    h[list(observer.wrench_indices)] = np.linspace(1.0, -2.0, len(observer.wrench_indices))
    tau = pin.computeGeneralizedGravity(model, data, q) + J.T @ h
    tau_ext = -J.T @ h
    dq = np.zeros(nv)
    observer.reset(q, dq)
    a = (1.0 - 0.5 * gain * DT) / (1.0 + 0.5 * gain * DT)
    scale = float(np.max(np.abs(tau_ext)))
    lag_bound = 1.01 * (gain * DT) ** 2 / (12.0 * np.e) * np.abs(tau_ext) + 1e-12 * scale
    for k in range(1, 101):
        h_hat = observer.update(q, dq, tau, DT)
        np.testing.assert_allclose(observer.residual, tau_ext * (1.0 - a**k), atol=1e-12 * scale)
        continuous = tau_ext * (1.0 - np.exp(-gain * k * DT))
        assert np.all(np.abs(observer.residual - continuous) <= lag_bound)
    # After 100 steps (K t >= 2) ĥ is the least-squares inverse of the filtered residual;
    # run on to 10 time constants of the slowest joint, where a^k < 1e-8.
    for _ in range(900):
        h_hat = observer.update(q, dq, tau, DT)
    np.testing.assert_allclose(h_hat, h, atol=1e-7 * float(np.max(np.abs(h))))
    np.testing.assert_array_equal(observer.h_hat, h_hat)


def test_recurrence_matches_dense_transcription(panda: ai.Robot) -> None:
    """(O1) by the trapezoidal rule, written in increments, on arbitrary (non-physical) data.

    ``r_{k+1} = a r_k + K/(1 + K dt/2) · (p_{k+1} − p_k − dt u_k − dt/2 (φ_k + φ_{k+1}))``
    is the same recurrence as the observer's accumulated form; only rounding separates
    them (1e-12 relative after 30 steps).
    """
    model = panda.model
    rng = np.random.default_rng(3)
    observer = MomentumObserver(panda, gain=40.0)
    data = model.createData()

    def momentum(q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        return pin.crba(model, data, q) @ dq

    q = pin.randomConfiguration(model)
    dq = rng.normal(size=panda.nv)
    observer.reset(q, dq)
    r = np.zeros(panda.nv)
    a = (1.0 - 20.0 * DT) / (1.0 + 20.0 * DT)
    b = 40.0 / (1.0 + 20.0 * DT)
    for _ in range(30):
        q_next = pin.integrate(model, q, DT * rng.normal(size=panda.nv))
        dq_next = dq + 0.01 * rng.normal(size=panda.nv)
        tau = rng.normal(size=panda.nv) * 10.0
        increment = (
            momentum(q_next, dq_next)
            - momentum(q, dq)
            - DT * tau
            - 0.5 * DT * (tau_ext_and_phi(model, q, dq) + tau_ext_and_phi(model, q_next, dq_next))
        )
        r = a * r + b * increment
        observer.update(q_next, dq_next, tau, DT)
        np.testing.assert_allclose(observer.residual, r, rtol=1e-10, atol=1e-12)
        q, dq = q_next, dq_next


# ---------------------------------------------------------------------- closed loop
def press_into_paper_surface(
    plant_robot: ai.Robot, observer: MomentumObserver, steps: int = 2000
) -> tuple[np.ndarray, np.ndarray, float]:
    """The paper arm pressing on the paper's surface with 0.8 N, as a Cartesian impedance.

    Torque ``u = g(q) + Jᵀ (Λ (K_p (x_d − x) − K_d ẋ) + h_d n)`` on the plant's exact model
    (Λ the operational-space inertia of the ``x``–``z`` task), with ``x_d`` at the
    equilibrium depth ``h_d / k``: the closed loop is critically damped in free space
    (``ω = 20 rad/s``) and settles at ``h = h_d n``. Returns the true wrench, ``ĥ`` and
    ``max |q̇|`` at the last step.
    """
    scenario = ai.scenarios.get("paper")
    contact = scenario.task.contact
    normal = contact.normal
    start = scenario.task.path.start - contact.penetration(scenario.task.path.start) * normal
    assert scenario.task.initial_guess is not None
    q0 = build_tracker(scenario).solve(scenario.task.initial_guess, start)  # tip on the surface
    x_d = start + contact.equilibrium_depth(scenario.task.desired_force) * normal
    plant = Plant(plant_robot, contact)
    plant.reset(q0)
    observer.reset(plant.q, plant.dq)
    model = plant_robot.model
    data = model.createData()
    tip, rows = plant_robot.tip_frame_id, [0, 2]
    h = np.zeros(6)
    h_hat = np.zeros(6)
    for _ in range(steps):
        q, dq = plant.q, plant.dq
        J = pin.computeFrameJacobian(model, data, q, tip, pin.LOCAL_WORLD_ALIGNED)[rows]
        x = data.oMf[tip].translation
        B = pin.crba(model, data, q)
        inertia = np.linalg.inv(J @ np.linalg.solve(B, J.T))
        force = inertia @ (400.0 * (x_d - x)[rows] - 40.0 * (J @ dq))
        force += scenario.task.desired_force * normal[rows]
        tau = pin.computeGeneralizedGravity(model, data, q) + J.T @ force
        plant.step(tau, DT)
        h_hat = observer.update(plant.q, plant.dq, tau, DT)
    plant.contact_wrench(h)
    return h, h_hat.copy(), float(np.max(np.abs(plant.dq)))


def test_contact_force_at_steady_state(paper_robot: ai.Robot) -> None:
    """Exact model: the normal estimate equals the true contact force at steady state.

    The target is 1 %; the check is far tighter because the trapezoidal (Tustin) form is
    exact for a constant ``τ_ext`` (DC gain 1, no integration error at rest) and after 2 s
    (40 observer time constants, the impedance's transient decayed to ``|q̇| < 1e-9``) the
    only error left is rounding: 1e-9 relative is a safe bound (measured ~1e-14).
    """
    observer = MomentumObserver(paper_robot, gain=GAIN, wrench=("fx", "fz"))
    h, h_hat, speed = press_into_paper_surface(paper_robot, observer)
    assert speed < 1e-9
    normal = ai.scenarios.get("paper").task.contact.normal
    force = float(normal @ h[:3])
    np.testing.assert_allclose(force, 0.8, rtol=1e-6)  # the loop settled where designed
    np.testing.assert_allclose(float(normal @ h_hat[:3]), force, rtol=1e-9)
    # The tangential estimate vanishes with the true (frictionless) tangential force, and
    # the components that are not estimated are exactly zero.
    assert abs(h_hat[0]) < 1e-9 * force
    np.testing.assert_array_equal(h_hat[[1, 3, 4, 5]], 0.0)


@pytest.mark.parametrize(("nominal_mass", "true_mass"), [(0.0, 0.5), (0.2, 0.5)])
def test_payload_error_biases_the_estimate_by_its_weight(
    paper_robot: ai.Robot, nominal_mass: float, true_mass: float
) -> None:
    """A wrong payload mass in the observer's model biases ``ĥ`` by the missing weight.

    At rest ``r → τ_ext + g_true − g_nominal``, and the extra gravity load of a point mass
    ``Δm`` at the tip is ``Jᵀ [0, 0, Δm g]``: it reads as the robot *lifting* with
    ``ĥ_z − h_z = Δm g`` (z up). Exact at steady state, so the tolerance is the same
    rounding bound as in the exact-model test (1e-9 relative).
    """
    plant_robot = paper_robot.with_payload(true_mass)
    nominal = paper_robot if nominal_mass == 0.0 else paper_robot.with_payload(nominal_mass)
    observer = MomentumObserver(paper_robot, gain=GAIN, model=nominal.model)
    h, h_hat, speed = press_into_paper_surface(plant_robot, observer)
    assert speed < 1e-9
    gravity = -float(paper_robot.model.gravity.linear[2])
    bias = (true_mass - nominal_mass) * gravity
    np.testing.assert_allclose(h_hat[2] - h[2], bias, rtol=1e-9)
    assert abs(h_hat[0] - h[0]) < 1e-9 * bias


def free_motion(
    robot: ai.Robot, observer: MomentumObserver, q0: np.ndarray, duration: float = 2.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Free motion under computed torque along multi-sine joint references (seeded).

    Returns per step: the residual, ``ĥ``, ``φ = Cᵀ q̇ − g − F q̇`` at the samples, and the
    smallest singular value of ``S J``.
    """
    model = robot.model
    data = model.createData()
    nv = robot.nv
    rng = np.random.default_rng(7)
    amplitude = rng.uniform(0.2, 0.5, nv)
    omega = 2.0 * np.pi * rng.uniform(0.3, 1.0, nv)
    phase = rng.uniform(0.0, 2.0 * np.pi, nv)
    plant = Plant(robot, None)
    plant.reset(q0)
    observer.reset(plant.q, plant.dq)
    rows = list(observer.wrench_indices)
    n = round(duration / DT)
    residual, h_hat, phi, smallest = (
        np.zeros((n, nv)),
        np.zeros((n, 6)),
        np.zeros((n, nv)),
        np.zeros(n),
    )
    for k in range(n):
        t = k * DT
        q, dq = plant.q, plant.dq
        q_d = pin.integrate(model, q0, amplitude * (np.sin(omega * t + phase) - np.sin(phase)))
        dq_d = amplitude * omega * np.cos(omega * t + phase)
        ddq_d = -amplitude * omega**2 * np.sin(omega * t + phase)
        ddq = ddq_d + 100.0 * pin.difference(model, q, q_d) + 20.0 * (dq_d - dq)
        tau = pin.rnea(model, data, q, dq, ddq) + model.damping * dq
        plant.step(tau, DT)
        h_hat[k] = observer.update(plant.q, plant.dq, tau, DT)
        residual[k] = observer.residual
        phi[k] = tau_ext_and_phi(model, plant.q, plant.dq)
        J = pin.computeFrameJacobian(
            model, data, plant.q, robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED
        )
        smallest[k] = np.linalg.svd(J[rows], compute_uv=False)[-1]
    return residual, h_hat, phi, smallest


def check_free_motion_bound(
    residual: np.ndarray, h_hat: np.ndarray, phi: np.ndarray, smallest: np.ndarray
) -> None:
    """``ĥ ≈ 0`` in free space, within the trapezoidal rule's error.

    ``u`` is held over each step, so it is integrated exactly; ``φ`` is integrated by the
    trapezoidal rule with local error ``dt³/12 · φ̈``. The filter's DC gain is 1 (and its
    impulse response positive), so ``|r| ≤ dt²/12 · max |φ̈|``. ``φ̈`` is only sampled here
    (second differences; ``φ̇`` kinks at every step as ``q̈`` jumps with the held torque),
    hence a factor 3. The plant's RK4 error on the samples is ``O(dt⁵)`` per step:
    negligible. Then ``|ĥ| ≤ |r| / σ_min(S J)``.
    """
    second_difference = np.diff(phi, 2, axis=0) / DT**2
    bound = DT**2 / 12.0 * float(np.max(np.abs(second_difference)))
    assert float(np.max(np.abs(residual))) <= 3.0 * bound
    wrench_bound = np.max(np.abs(residual), axis=1) * np.sqrt(residual.shape[1]) / smallest
    assert np.all(np.linalg.norm(h_hat, axis=1) <= wrench_bound + 1e-15)


def test_free_motion_estimate_vanishes(panda: ai.Robot) -> None:
    """7-DOF arm moving fast (|q̇_d| up to 2.5 rad/s) in free space: ``ĥ`` stays ≈ 0.

    Measured: ``max |r| = 1.5e-4 N m``, half the trapezoidal bound; explicit Euler on the
    same data gives ``6e-2 N m`` (its bound ``dt/2 · max |φ̇|``).
    """
    observer = MomentumObserver(panda, gain=GAIN)
    results = free_motion(panda, observer, panda.reference_posture)
    check_free_motion_bound(*results)
    # Against the arm's weights of tens of newtons, the estimate is below 1 mN (~3.4e-4 N).
    assert float(np.max(np.abs(results[1]))) < 1e-3


def test_continuous_joints(kinova: ai.Robot) -> None:
    """nq != nv (Kinova: three continuous joints, nq = 9, nv = 6) in free motion."""
    assert kinova.nq != kinova.nv
    q0 = pin.integrate(
        kinova.model, kinova.reference_posture, np.array([0.3, -0.5, 0.8, 0.4, -0.6, 0.5])
    )  # away from the straight-up singular neutral posture
    observer = MomentumObserver(kinova, gain=GAIN)
    results = free_motion(kinova, observer, q0, duration=1.0)
    assert np.all(np.isfinite(results[1]))
    check_free_motion_bound(*results)


def test_coulomb_friction_is_modelled(paper_robot: ai.Robot) -> None:
    """With Coulomb friction in the plant, the observer subtracts ``F_c tanh(q̇ / v_c)``.

    Free motion of the paper arm with ``F_c = 0.2 N m``: one whose model omits the
    friction reports it as an external torque (``|r|`` of the order of ``F_c``). The
    exact-model observer is limited by the sampling of the smooth sign: at a velocity
    reversal ``tanh(q̇ / v_c)`` swings by ``2 F_c`` within about one step (``|q̈| ~ 20
    rad/s²`` crosses ``±v_c = ±0.01 rad/s`` in ~1 ms). The trapezoidal rule's error on a
    step where a monotone integrand spans ``2 F_c`` is at most ``F_c dt``; ``r`` takes
    ``K_O/(1 + K_O dt/2)`` of it and then forgets it with time constant ``1/K_O``, so
    ``|r| ≤ K_O F_c dt`` (1e-2 N m; measured ~2e-3).
    """
    model = paper_robot.model.copy()
    model.friction = np.full(paper_robot.nv, 0.2)
    robot = dataclasses.replace(paper_robot, model=model)
    exact = MomentumObserver(robot, gain=GAIN)
    residual, *_ = free_motion(robot, exact, robot.reference_posture, duration=1.0)
    blind = MomentumObserver(robot, gain=GAIN, model=paper_robot.model)
    blind_residual, *_ = free_motion(robot, blind, robot.reference_posture, duration=1.0)
    assert float(np.max(np.abs(blind_residual))) > 0.5 * 0.2
    assert float(np.max(np.abs(residual))) < GAIN * 0.2 * DT


# ---------------------------------------------------------------------- API and errors
def test_outputs_and_defaults(paper_robot: ai.Robot) -> None:
    observer = MomentumObserver(paper_robot)
    assert observer.wrench == paper_robot.wrench
    np.testing.assert_array_equal(observer.gain, np.full(paper_robot.nv, 50.0))
    q = np.array([0.3, -1.2])
    observer.reset(q, np.zeros(2))
    np.testing.assert_array_equal(observer.h_hat, 0.0)
    np.testing.assert_array_equal(observer.residual, 0.0)
    out = observer.update(q, [0.0, 0.0], [1.0, 2.0], DT)  # lists are accepted
    assert out.shape == (6,)
    assert observer.update(q, np.zeros(2), np.ones(2), DT) is out  # the internal buffer
    copy = observer.residual
    copy[:] = 1e9
    assert np.all(observer.residual != 1e9)
    assert observer.h_hat is not observer.h_hat


def test_invalid_construction(paper_robot: ai.Robot, panda: ai.Robot) -> None:
    with pytest.raises(ai.InvalidArgument, match="robot"):
        MomentumObserver(paper_robot.model)
    for gain in (0.0, -1.0, np.ones(3), np.array([1.0, -1.0]), "fast"):
        with pytest.raises(ai.InvalidArgument, match="gain"):
            MomentumObserver(paper_robot, gain=gain)
    with pytest.raises(ai.NonFiniteValue, match="gain"):
        MomentumObserver(paper_robot, gain=np.nan)
    for wrench in (("fx", "fw"), ("fx", "fx"), (), ("fx", "fy", "fz"), "fx"):
        with pytest.raises(ai.InvalidArgument, match="wrench"):
            MomentumObserver(paper_robot, wrench=wrench)  # type: ignore[arg-type]
    with pytest.raises(ai.InvalidArgument, match="model"):
        MomentumObserver(paper_robot, model=panda.model)
    with pytest.raises(ai.InvalidArgument, match="model"):
        MomentumObserver(paper_robot, model="model")
    with pytest.raises(ai.InvalidArgument, match="coulomb_velocity"):
        MomentumObserver(paper_robot, coulomb_velocity=0.0)


def test_invalid_steps(paper_robot: ai.Robot) -> None:
    observer = MomentumObserver(paper_robot, gain=GAIN)
    q, dq, tau = np.array([0.3, -1.2]), np.zeros(2), np.ones(2)
    with pytest.raises(ai.AdaptiveInteractionError, match="reset"):
        observer.update(q, dq, tau, DT)
    with pytest.raises(ai.InvalidArgument, match="q"):
        observer.reset(np.zeros(3), dq)
    with pytest.raises(ai.NonFiniteValue, match="dq"):
        observer.reset(q, [np.nan, 0.0])
    observer.reset(q, dq)
    observer.update(q, dq, tau, DT)
    before = (observer.residual, observer.h_hat)
    bad_calls = [
        ((np.zeros(3), dq, tau, DT), ai.InvalidArgument, "q"),
        ((q, np.zeros((2, 1)), tau, DT), ai.InvalidArgument, "dq"),
        ((q, dq, np.ones(3), DT), ai.InvalidArgument, "tau"),
        ((q, dq, "torque", DT), ai.InvalidArgument, "tau"),
        ((np.array([np.inf, 0.0]), dq, tau, DT), ai.NonFiniteValue, "q"),
        ((q, dq, np.array([0.0, np.nan]), DT), ai.NonFiniteValue, "tau"),
        ((q, dq, tau, 0.0), ai.InvalidArgument, "dt"),
        ((q, dq, tau, -DT), ai.InvalidArgument, "dt"),
        ((q, dq, tau, np.nan), ai.NonFiniteValue, "dt"),
        ((q, dq, tau, 2.0 / GAIN * 1.01), ai.InvalidArgument, "dt"),  # K_O dt > 2
    ]
    for args, error, argument in bad_calls:
        with pytest.raises(error, match=argument) as info:
            observer.update(*args)  # type: ignore[arg-type]
        assert info.value.argument == argument
        # A rejected step leaves the state as it was.
        np.testing.assert_array_equal(observer.residual, before[0])
        np.testing.assert_array_equal(observer.h_hat, before[1])
    observer.update(q, dq, tau, 2.0 / GAIN)  # K_O dt = 2 is the accepted limit


# ---------------------------------------------------------------------- contract details
def test_messages_name_argument_expectation_and_value(paper_robot: ai.Robot, panda: ai.Robot):
    """Each refusal's whole message: the argument, what was expected, what came."""
    link1 = ai.load_robot("paper_2dof", tip_frame="link1", tip_offset=(0.0, 0.0, -0.1))
    link2 = ai.load_robot("paper_2dof", tip_frame="link2", tip_offset=(0.0, 0.0, -0.1))
    assert link1.tip_frame_id == paper_robot.model.nframes  # the added frame is the last
    cases = [
        (lambda: MomentumObserver(paper_robot.model), "robot: expected an adaptive_interaction "
         "Robot, got Model"),
        (lambda: MomentumObserver(paper_robot, model="model"), "model: expected a "
         "pinocchio.Model, got str"),
        (lambda: MomentumObserver(paper_robot, model=panda.model), "model: expected a model of "
         "the robot's sizes (nq, nv) = (2, 2), got (nq, nv) = (7, 7)"),
        # The tip frame one past the model's frames, and a frame of another name.
        (lambda: MomentumObserver(link1, model=paper_robot.model), "model: expected a model "
         "whose frame 10 is the robot's tip frame 'link1_tool_point', got a model with other "
         "frames"),
        (lambda: MomentumObserver(link2, model=link1.model), "model: expected a model whose "
         "frame 10 is the robot's tip frame 'link2_tool_point', got a model with other frames"),
        (lambda: MomentumObserver(paper_robot, wrench=("fx", "fy", "fz")), "wrench: expected "
         "at most nv = 2 components (S J must have full row rank), got ('fx', 'fy', 'fz')"),
    ]  # fmt: skip
    for call, message in cases:
        with pytest.raises(ai.InvalidArgument) as info:
            call()
        assert str(info.value) == message
    for kwargs, argument in [
        ({"gain": -1.0}, "gain"),
        ({"gain": np.array([1.0, 0.0])}, "gain"),
        ({"coulomb_velocity": 0.0}, "coulomb_velocity"),
        ({"coulomb_velocity": np.array([0.01, -0.01])}, "coulomb_velocity"),
        ({"coulomb_velocity": np.ones(3)}, "coulomb_velocity"),
    ]:
        with pytest.raises(ai.InvalidArgument) as info:
            MomentumObserver(paper_robot, **kwargs)
        assert info.value.argument == argument
        assert str(info.value).startswith(f"{argument}: expected ")

    observer = MomentumObserver(paper_robot, gain=GAIN)
    assert observer.robot is paper_robot
    q, dq, tau = np.array([0.3, -1.2]), np.zeros(2), np.ones(2)
    with pytest.raises(ai.AdaptiveInteractionError) as error:
        observer.update(q, dq, tau, DT)
    assert str(error.value) == "update: the observer has no initial state; call reset(q, dq) first"
    for args, argument in [((np.zeros(3), dq), "q"), ((q, np.zeros(3)), "dq")]:
        with pytest.raises(ai.InvalidArgument) as info:
            observer.reset(*args)
        assert info.value.argument == argument
    observer.reset(q, dq)
    with pytest.raises(ai.InvalidArgument) as info:
        observer.update(q, dq, tau, 0.05)
    assert str(info.value) == (
        "dt: expected max(gain) · dt <= 2, i.e. dt <= 0.04 s for gain 50 1/s, got 0.05"
    )


def test_other_float_types_are_converted_exactly(panda: ai.Robot) -> None:
    """float32 (or mixed) inputs give exactly what their float64 values give: they are
    converted (exactly) before use, never computed in float32 (with Coulomb friction and a
    scalar ``v_c``, a float32 ``q̇`` would make ``q̇ / v_c`` a float32 product)."""
    model = panda.model.copy()
    model.friction = np.full(panda.nv, 0.5)
    panda = dataclasses.replace(panda, model=model)
    rng = np.random.default_rng(12)
    q0 = pin.neutral(model) + 0.3
    states = [
        (q0 + 0.01 * k, 0.1 * rng.normal(size=panda.nv), 10.0 * rng.normal(size=panda.nv))
        for k in range(4)
    ]
    kinds = [
        (np.float32, np.float64, np.float64),
        (np.float32, np.float32, np.float64),
        (np.float64, np.float64, np.float32),
        (np.float32, np.float32, np.float32),
    ]
    for kind in kinds:
        narrow = [tuple(x.astype(t) for x, t in zip(state, kind, strict=True)) for state in states]
        wide = [tuple(x.astype(np.float64) for x in state) for state in narrow]
        results = []
        for inputs in (narrow, wide):
            observer = MomentumObserver(panda, gain=GAIN)
            observer.reset(inputs[0][0], inputs[0][1])
            for q, dq, tau in inputs[1:]:
                observer.update(q, dq, tau, DT)
            results.append(observer.residual)
        np.testing.assert_array_equal(results[0], results[1])
        assert np.max(np.abs(results[1])) > 0.0


def test_coulomb_term_per_joint_velocity_scale(panda: ai.Robot) -> None:
    """``φ`` with ``F_c tanh(q̇ / v_c)`` (``F_c = 1`` N m on every joint, one ``v_c`` per
    joint): the recurrence against the dense transcription, as without friction
    (1e-10 relative: rounding only)."""
    model = panda.model.copy()
    model.friction = np.ones(panda.nv)
    robot = dataclasses.replace(panda, model=model)
    v_c = np.linspace(0.05, 0.2, panda.nv)
    observer = MomentumObserver(robot, gain=40.0, coulomb_velocity=v_c)
    np.testing.assert_array_equal(observer.coulomb_velocity, v_c)
    assert isinstance(MomentumObserver(robot, coulomb_velocity=0.02).coulomb_velocity, float)
    data = model.createData()

    def phi(q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        return tau_ext_and_phi(model, q, dq) - model.friction * np.tanh(dq / v_c)

    rng = np.random.default_rng(13)
    q, dq = pin.neutral(model) + 0.2, 0.1 * rng.normal(size=panda.nv)
    observer.reset(q, dq)
    r = np.zeros(panda.nv)
    a, b = (1.0 - 20.0 * DT) / (1.0 + 20.0 * DT), 40.0 / (1.0 + 20.0 * DT)
    for _ in range(20):
        q_next = pin.integrate(model, q, DT * dq)
        dq_next = dq + 0.02 * rng.normal(size=panda.nv)
        tau = 5.0 * rng.normal(size=panda.nv)
        increment = (
            pin.crba(model, data, q_next) @ dq_next
            - pin.crba(model, data, q) @ dq
            - DT * tau
            - 0.5 * DT * (phi(q, dq) + phi(q_next, dq_next))
        )
        r = a * r + b * increment
        observer.update(q_next, dq_next, tau, DT)
        np.testing.assert_allclose(observer.residual, r, rtol=1e-10, atol=1e-12)
        q, dq = q_next, dq_next
    # The friction term matters here: without it the residual is another one.
    assert np.max(np.abs(r)) > 1e-3


def test_singular_configuration_gives_the_minimum_norm_estimate(paper_robot: ai.Robot):
    """The paper arm stretched (``q = 0``): its tip Jacobian has no ``x`` row, ``S J Jᵀ Sᵀ``
    is exactly singular, and (O2) returns the minimum-norm least-squares ``ĥ``
    (``−((S J)ᵀ)⁺ r``): ``ĥ_x = 0`` whatever the true ``h_x``, ``ĥ_z → h_z``."""
    model = paper_robot.model
    data = model.createData()
    q, dq = np.zeros(2), np.zeros(2)
    J = pin.computeFrameJacobian(model, data, q, paper_robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED)
    JS = J[[0, 2]]
    np.testing.assert_array_equal(JS[0], 0.0)  # the singular direction, exactly
    h = np.array([3.0, 0.0, -2.0, 0.0, 0.0, 0.0])
    tau = pin.computeGeneralizedGravity(model, data, q) + J.T @ h
    observer = MomentumObserver(paper_robot, gain=GAIN, wrench=("fx", "fz"))
    observer.reset(q, dq)
    pseudo_inverse = np.linalg.pinv(JS.T)
    for _ in range(600):  # 30 time constants: a^600 < 1e-13
        h_hat = observer.update(q, dq, tau, DT)
        expected = -pseudo_inverse @ observer.residual
        np.testing.assert_allclose(h_hat[[0, 2]], expected, rtol=1e-12, atol=1e-15)
    assert h_hat[0] == pytest.approx(0.0, abs=1e-15)
    np.testing.assert_allclose(h_hat[2], -2.0, rtol=1e-9)
