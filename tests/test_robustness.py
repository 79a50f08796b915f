"""Contact detection, fault injection and robustness campaigns."""

from __future__ import annotations

import dataclasses
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.analysis.sweep import SweepResult, sweep
from adaptive_interaction.analysis.variant import Variant, apply_variant, run_variant
from adaptive_interaction.control.contact_detection import ContactDetection, ContactDetector
from adaptive_interaction.errors import InvalidArgument, ScenarioNotFound
from adaptive_interaction.simulation import PinocchioPlant as Plant
from adaptive_interaction.simulation.faults import Faults, PayloadChange, SurfaceStep

NORMAL = np.array([0.0, 0.0, -1.0])


def _wrench(normal_force: float) -> np.ndarray:
    return np.r_[normal_force * NORMAL, np.zeros(3)]


def test_detector_hysteresis_and_dwell() -> None:
    settings = ContactDetection(on_force=0.5, off_force=0.2, dwell_time=0.01)
    detector = ContactDetector(NORMAL, settings)
    dt = 1e-3
    for _ in range(100):  # between the thresholds: never in contact
        assert not detector.update(_wrench(0.4), dt)
    for _ in range(9):  # above, but shorter than the dwell
        assert not detector.update(_wrench(0.6), dt)
    assert not detector.update(_wrench(0.1), dt)  # interrupted: the timer restarts
    for _ in range(9):
        detector.update(_wrench(0.6), dt)
    assert not detector.in_contact
    assert detector.update(_wrench(0.6), dt)  # the 10th step of 1 ms: dwell reached
    for _ in range(100):  # between the thresholds: stays in contact
        assert detector.update(_wrench(0.3), dt)
    for _ in range(10):
        detector.update(_wrench(0.1), dt)
    assert not detector.in_contact and detector.switches == 2


def test_detector_tare_subtracts_the_bias() -> None:
    detector = ContactDetector(NORMAL, ContactDetection(on_force=0.5, off_force=0.2, dwell_time=0))
    detector.tare(_wrench(3.0))
    assert not detector.update(_wrench(3.4), 1e-3)  # 0.4 N above the bias
    assert detector.update(_wrench(3.6), 1e-3)
    np.testing.assert_allclose(detector.tared(_wrench(3.6))[:3] @ NORMAL, 0.6)


def test_bad_detection_and_fault_settings() -> None:
    with pytest.raises(InvalidArgument, match="off_force"):
        ContactDetection(on_force=0.2, off_force=0.3)
    with pytest.raises(InvalidArgument, match="free_phase"):
        ContactDetection(on_force=0.2, off_force=0.1, free_phase="fixed")  # type: ignore[arg-type]
    with pytest.raises(InvalidArgument, match="measurement_delay"):
        Faults(measurement_delay=-1)
    with pytest.raises(InvalidArgument, match="rate_jitter"):
        Faults(rate_jitter=0.9)
    with pytest.raises(InvalidArgument, match="stiffness_factor"):
        Faults(stiffness_factor=0.0)
    with pytest.raises(InvalidArgument, match="surface_step.depth"):
        SurfaceStep(1.0, 1.0, -0.01)
    with pytest.raises(InvalidArgument, match="payload_change"):
        Faults(payload_change=0.5)  # type: ignore[arg-type]
    with pytest.raises(InvalidArgument, match="faults"):
        ai.scenarios.get("paper").replace(faults=None)


@pytest.fixture(scope="module")
def paper() -> ai.simulation.Scenario:
    return ai.scenarios.get("paper")


def _normal(log: ai.simulation.Log, scenario: ai.simulation.Scenario) -> tuple[np.ndarray, ...]:
    n = scenario.task.contact.normal
    return log.h[:, :3] @ n, log.h_hat[:, :3] @ n


def test_loss_and_return_of_contact_switch_phases(paper: ai.simulation.Scenario) -> None:
    """The surface retreats 3 mm (3.75× the 0.8 mm equilibrium depth) for 0.5 s: the tip
    loses contact, the detector switches back to the approach, and contact is found again;
    the force then returns to within 5 % of h_d (the paper scenario's tolerance). The
    task is lengthened to 10 s: tare (1 s), approach (3 mm at 2 mm/s) and re-approach."""
    scenario = paper.replace(
        task_duration=10.0,
        contact_detection=ContactDetection.for_force(paper.task.desired_force),
        faults=Faults(surface_step=SurfaceStep(start=4.0, duration=0.5, depth=0.003)),
    )
    log = ai.simulate(scenario)
    force, estimate = _normal(log, scenario)
    retracted = (log.t >= 4.0) & (log.t < 4.5)
    assert np.any(force[retracted] == 0.0)  # contact really lost
    changes = np.flatnonzero(np.diff(log.in_contact.astype(int)))
    assert len(changes) >= 3  # touch, loss, touch again
    assert log.in_contact[-1]
    assert set(log.phase) == {"contact"}  # law (15) throughout (the default out of contact)
    final = log.t >= log.t[-1] - scenario.task.window
    assert (
        abs(np.mean(force[final]) - scenario.task.desired_force)
        < 0.05 * scenario.task.desired_force
    )
    assert (
        abs(np.mean(estimate[final]) - scenario.task.desired_force)
        < 0.05 * scenario.task.desired_force
    )


def test_delay_jitter_and_noise_keep_the_estimate(paper: ai.simulation.Scenario) -> None:
    """Realistic sensing (1e-5 rad encoder, 1e-3 rad/s velocity noise), one period of delay
    and 10 % rate jitter: the normal-force estimate stays within 5 % of h_d."""
    scenario = paper.replace(
        encoder_resolution=1e-5,
        velocity_noise=1e-3,
        seed=3,
        faults=Faults(measurement_delay=1, rate_jitter=0.1),
    )
    log = ai.simulate(scenario)
    dt = np.diff(log.t)
    assert dt.min() < 0.95 * scenario.dt and dt.max() > 1.05 * scenario.dt  # jitter applied
    assert np.all(dt >= 0.9 * scenario.dt - 1e-12) and np.all(dt <= 1.1 * scenario.dt + 1e-12)
    _, estimate = _normal(log, scenario)
    final = log.t >= log.t[-1] - scenario.task.window
    assert (
        abs(np.mean(estimate[final]) - scenario.task.desired_force)
        < 0.05 * scenario.task.desired_force
    )


def test_stiffness_factor_changes_the_penetration_not_the_force(
    paper: ai.simulation.Scenario,
) -> None:
    """A surface twice as stiff as the nominal: the force loop regulates the force, so the
    depth halves (within 5 %) and the force stays at h_d (within 1 %, the paper target)."""
    log = ai.simulate(paper.replace(faults=Faults(stiffness_factor=2.0)))
    force, _ = _normal(log, paper)
    final = log.t >= log.t[-1] - paper.task.window
    depth = np.mean((log.x[final] - paper.task.contact.point) @ paper.task.contact.normal)
    expected = paper.task.desired_force / (2.0 * paper.task.contact.stiffness)
    assert abs(depth - expected) < 0.05 * expected
    assert abs(np.mean(force[final]) - paper.task.desired_force) < 0.01 * paper.task.desired_force


def test_unannounced_payload_biases_the_estimate_by_its_weight(
    paper: ai.simulation.Scenario,
) -> None:
    """With ``π̂`` frozen, a payload's weight is indistinguishable from a contact force
    (both are constant forces at the tip). The weight ``m g`` pulls the tip along ``n``
    (down), which the estimator reads as the environment pushing the tip, i.e. as the
    robot exerting ``−m g`` along ``n``: ``n·(ĥ − h) = −m g`` (within 5 %, the loop's
    residual error at the end of the run)."""
    mass = 0.02
    log = ai.simulate(paper.replace(faults=Faults(payload_change=PayloadChange(2.0, mass))))
    force, estimate = _normal(log, paper)
    final = log.t >= log.t[-1] - paper.task.window
    bias = np.mean(estimate[final] - force[final])
    weight = mass * 9.81
    assert abs(bias + weight) < 0.05 * weight


def test_plant_torque_saturation_clips_at_the_effort_limits() -> None:
    robot = ai.load_robot("paper_2dof")
    limit = np.asarray(robot.model.effortLimit)
    clipped = Plant(robot, None, torque_saturation=True)
    free = Plant(robot, None)
    clipped.reset(np.zeros(2))
    free.reset(np.zeros(2))
    reference = Plant(robot, None)
    reference.reset(np.zeros(2))
    huge = 10.0 * limit
    clipped.step(huge, 1e-3)
    free.step(huge, 1e-3)
    reference.step(limit.copy(), 1e-3)
    np.testing.assert_allclose(clipped.dq, reference.dq, rtol=1e-12)
    assert np.all(np.abs(free.dq) > np.abs(clipped.dq))


def test_variants_are_reproducible_and_apply() -> None:
    assert Variant.draw(3, 7) == Variant.draw(3, 7)
    assert Variant.draw(3, 7) != Variant.draw(4, 7)
    scenario = apply_variant(ai.scenarios.get("paper"), Variant.draw(0, 0), safeguards=True)
    assert scenario.estimation.safeguards is not None and scenario.contact_detection is not None
    assert scenario.faults.torque_saturation
    off = apply_variant(ai.scenarios.get("paper"), Variant.draw(0, 0), safeguards=False)
    assert off.estimation.safeguards is None


def test_apply_variant_applies_every_perturbation() -> None:
    """Each field of a hand-made variant lands where it should: the model error scales each
    body's 10 parameters by one factor in ``1 ± model_error`` (not all 1), gains are scaled,
    adaptation sped up, sensing and faults set, the payload's weight is ``payload · h_d``."""
    from adaptive_interaction.analysis.variant import default_safeguards

    paper = ai.scenarios.get("paper")
    variant = Variant(
        index=4, seed=123, encoder_resolution=1e-4, position_noise=2e-5, velocity_noise=1e-3,
        measurement_delay=1, rate_jitter=0.05, stiffness_factor=2.0, model_error=0.2,
        gain_factor=1.5, payload=0.5, contact_loss=True, adaptation_factor=4.0,
    )  # fmt: skip
    out = apply_variant(paper, variant, safeguards=False)
    regressor = ai.Regressor(paper.robot)
    truth = regressor.true_parameters()
    initial = np.asarray(out.estimation.initial_parameters)
    ratio = (initial / np.where(truth == 0, 1.0, truth))[: regressor.n_inertial].reshape(-1, 10)
    nonzero = truth[: regressor.n_inertial].reshape(-1, 10) != 0
    factors = [row[mask][0] for row, mask in zip(ratio, nonzero, strict=True)]
    for row, mask, factor in zip(ratio, nonzero, factors, strict=True):
        np.testing.assert_allclose(row[mask], factor, rtol=1e-14)  # one factor per body
    assert all(0.8 <= f <= 1.2 for f in factors) and max(abs(f - 1) for f in factors) > 0.01
    np.testing.assert_array_equal(initial[regressor.n_inertial :], truth[regressor.n_inertial :])
    gains = paper.gains
    np.testing.assert_allclose(out.gains.k_d, np.asarray(gains.k_d) * 1.5)
    np.testing.assert_allclose(out.gains.lam, np.asarray(gains.lam) * 1.5)
    np.testing.assert_allclose(out.gains.k_pi, np.asarray(gains.k_pi) / 4.0)
    np.testing.assert_allclose(out.gains.k_h, np.asarray(gains.k_h) / 4.0)
    assert (out.sensing.encoder_resolution, out.sensing.position_noise) == (1e-4, 2e-5)
    assert out.sensing.velocity_noise == 1e-3 and out.seed == 123 and out.name == "paper#4"
    faults = out.faults
    assert (faults.measurement_delay, faults.rate_jitter, faults.stiffness_factor) == (1, 0.05, 2.0)
    assert faults.torque_saturation and faults.surface_step is not None
    assert faults.surface_step.depth == pytest.approx(3 * 0.8 / 1000.0, rel=1e-12)
    weight = faults.payload_change.mass * out.plant_model.gravity_magnitude
    assert weight == pytest.approx(0.5 * 0.8, rel=1e-12)
    assert out.contact_detection == ContactDetection.for_force(0.8)
    assert out.estimation.safeguards is None
    guarded = apply_variant(paper, variant, safeguards=True)
    expected_guard = default_safeguards(paper)
    assert guarded.estimation.safeguards is not None
    assert guarded.estimation.safeguards.max_force == expected_guard.max_force
    np.testing.assert_array_equal(
        guarded.estimation.safeguards.parameter_upper, expected_guard.parameter_upper
    )
    exact = apply_variant(paper, dataclasses.replace(variant, model_error=0.0, payload=0.0))
    np.testing.assert_array_equal(exact.estimation.initial_parameters, truth)
    assert exact.faults.payload_change is None


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_run_variant_reports_divergence_instead_of_raising() -> None:
    """A run that blows up is reported as diverged with its reason: a surface 1e9 times
    stiffer (1e12 N/m against ~25 kg of effective mass: ω dt ≈ 200, far past the stability
    limit of the plant's RK4 at 1 kHz) makes the state non-finite at the touch."""
    variant = Variant.draw(0, 0)
    unstable = Variant(**{**variant.__dict__, "stiffness_factor": 1e9})
    outcome = run_variant("paper", unstable, safeguards=False)
    assert outcome["diverged"] and "SimulationDiverged" in outcome["reason"]


@pytest.mark.slow
def test_sweep_runs_through_any_executor() -> None:
    """Two runs in a thread pool (the same interface as a process pool or a Dask client's
    executor) give the same outcomes as running the variants directly."""
    with ThreadPoolExecutor(max_workers=2) as pool:
        result = sweep("paper", runs=2, seed=5, executor=pool)
    assert isinstance(result, SweepResult) and len(result.runs) == 2
    direct = run_variant("paper", Variant.draw(1, 5), safeguards=True)
    assert result.runs[1]["final_force_error"] == direct["final_force_error"]
    assert direct["warnings"] == []  # (nothing to warn of in this variant)
    # K_D 200 times the paper's is too heavy for the arm at 1 kHz: the run says so in its
    # outcome, not on the console.
    paper = ai.scenarios.get("paper")
    g = paper.gains
    heavy = ai.Gains(k_d=200 * np.asarray(g.k_d), lam=g.lam, k_pi=g.k_pi, k_h=g.k_h)
    outcome = run_variant(paper.replace(gains=heavy, task_duration=0.3), Variant.draw(1, 5))
    assert any(text.startswith("DivergingDamping: ") for text in outcome["warnings"])
    summary = result.summary()
    assert summary["runs"] == 2 and summary["diverged"] == result.diverged
    assert "| final force error |" in result.table()


def test_sweep_on_a_dask_local_cluster() -> None:
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        result = sweep("paper", runs=1, seed=5, executor=client.get_executor())
    assert len(result.runs) == 1 and not result.runs[0]["diverged"]


def test_sweep_rejects_bad_arguments(tmp_path: object) -> None:
    with pytest.raises(ScenarioNotFound):
        sweep("nope", runs=2)
    with pytest.raises(InvalidArgument, match="runs"):
        sweep("paper", runs=0)
    with pytest.raises(InvalidArgument, match="seed"):
        sweep("paper", runs=1, seed=-1)
    with pytest.raises(InvalidArgument, match="executor"):
        sweep("paper", runs=1, executor="pool")  # type: ignore[arg-type]


def test_stress_variants_are_wider_and_reproducible() -> None:
    nominal = [Variant.draw(i, 0) for i in range(50)]
    stress = [Variant.draw(i, 0, stress=True) for i in range(50)]
    assert Variant.draw(7, 0, stress=True) == stress[7]
    assert max(v.measurement_delay for v in nominal) <= 1
    assert max(v.measurement_delay for v in stress) == 3
    assert max(v.adaptation_factor for v in nominal) == 1.0
    assert max(v.adaptation_factor for v in stress) > 10.0
    assert max(v.velocity_noise for v in stress) > 5 * max(v.velocity_noise for v in nominal)


def test_a_scenario_is_checked_at_its_longest_jittered_period() -> None:
    """Rate jitter j lengthens a period to dt (1 + j); the controller refuses Λ dt > 0.5 and
    the observer K_O dt > 2 at that step, so the scenario refuses them when it is made
    instead of a run stopping midway (K_O = 1900 /s at 1 kHz, j = 0.5: K_O dt = 2.85 at the
    longest period; accepted without jitter, refused with it)."""
    paper = ai.scenarios.get("paper")
    jittery = Faults(rate_jitter=0.5)
    paper.replace(observer_gain=1900.0)
    with pytest.raises(InvalidArgument, match="observer_gain.*0.5 jitter"):
        paper.replace(observer_gain=1900.0, faults=jittery)
    paper.replace(observer_gain=1300.0, faults=jittery)  # K_O dt = 1.95
    paper.replace(gains=dataclasses.replace(paper.gains, lam=400.0))  # Λ dt = 0.4
    with pytest.raises(InvalidArgument, match="gains.lam"):
        paper.replace(gains=dataclasses.replace(paper.gains, lam=400.0), faults=jittery)


def test_more_bad_arguments_are_named() -> None:
    paper = ai.scenarios.get("paper")
    with pytest.raises(InvalidArgument, match="max_workers"):
        sweep("paper", runs=1, max_workers=1.5)  # type: ignore[arg-type]
    with pytest.raises(InvalidArgument, match="stress"):
        sweep("paper", runs=1, stress="yes")  # type: ignore[arg-type]
    with pytest.raises(InvalidArgument, match="index"):
        Variant.draw(-1, 0)
    with pytest.raises(InvalidArgument, match="scenario"):
        apply_variant("paper", Variant.draw(0, 0))  # type: ignore[arg-type]
    with pytest.raises(InvalidArgument, match=r"ai\.scenarios\.get\('paper'\) builds it"):
        ai.simulate("paper")  # type: ignore[arg-type]
    with pytest.raises(InvalidArgument, match="seed"):
        paper.replace(seed=-1)
    with pytest.raises(InvalidArgument, match="parametrization"):
        paper.replace(parametrization="cholesky")
    with pytest.raises(InvalidArgument, match="observer_gain"):
        paper.replace(observer_gain=5000.0)  # K_O dt = 5 at 1 kHz
    with pytest.raises(InvalidArgument, match="overrides"):
        ContactDetection.for_force(0.8, dwell=0.1)
    detector = ContactDetector(NORMAL, ContactDetection(on_force=0.5, off_force=0.2))
    with pytest.raises(InvalidArgument, match="h_hat"):
        detector.tared(np.zeros(3))
    assert Faults(measurement_delay=np.int64(2)).measurement_delay == 2


def test_fault_activity() -> None:
    """``Faults.active`` is whether anything differs from ``Faults()``; a surface step is
    retracted on ``[start, start + duration)``."""
    assert not Faults().active
    assert Faults(measurement_delay=1).active and Faults(torque_saturation=True).active
    assert Faults(stiffness_factor=2.0).active and not Faults(stiffness_factor=1.0).active
    step = SurfaceStep(1.0, 0.5, 0.01)
    assert Faults(surface_step=step).active
    assert [step.active(t) for t in (0.999, 1.0, 1.25, 1.499, 1.5)] == [
        False, True, True, True, False,
    ]  # fmt: skip


def test_plant_tip_position_at_the_state_or_a_given_q() -> None:
    """``tip_position()`` is the tip at the current state, ``tip_position(q)`` at ``q``
    (the frame placement from Pinocchio's forward kinematics), a copy each time."""
    import pinocchio as pin

    robot = ai.load_robot("paper_2dof")
    plant = Plant(robot, None)
    q0, q1 = np.array([0.3, -1.2]), np.array([-0.4, 0.9])
    plant.reset(q0)
    data = robot.model.createData()
    for q in (q0, q1):
        pin.framesForwardKinematics(robot.model, data, q)
        expected = data.oMf[robot.tip_frame_id].translation
        np.testing.assert_allclose(plant.tip_position(q), expected, atol=1e-15)
    first = plant.tip_position()
    np.testing.assert_allclose(first, plant.tip_position(q0), atol=0)
    first[:] = 9.0
    assert not np.any(plant.tip_position() == 9.0)


def test_the_sweep_summary_counts_the_runs_inside_their_bound() -> None:
    """Of four finished runs three lie inside their bound; of the two without a mid-task
    payload, one. A diverged run counts in neither."""

    def run(payload: float, inside: bool, error: float) -> dict:
        return {
            "variant": {"payload": payload},
            "diverged": False,
            "final_force_error": error,
            "final_estimate_error": error,
            "final_error_bound": 0.1,
            "inside_bound": inside,
            "max_tracking_error": 1e-3,
            "time_to_contact": 1.0,
        }

    runs = [run(0.0, True, 0.01), run(0.0, False, 0.2), run(0.1, True, 0.1), run(0.2, True, 0.05)]
    runs.append({"variant": {"payload": 0.0}, "diverged": True, "reason": "x"})
    result = SweepResult(scenario="paper", seed=0, safeguards=True, runs=runs)
    summary = result.summary()
    assert summary["inside_bound"] == 0.75 and summary["inside_bound_no_payload"] == 0.5
    assert summary["final_force_error_no_payload"]["max"] == 0.2
    assert summary["final_force_error"]["max"] == 0.2
    table = result.table()
    assert "| true force inside the reported bound | 75 % of runs |" in table
    assert "| the same, runs without a mid-task payload | 50 % of runs |" in table
    assert summary["warned_runs"] == {} and "Runs warned" not in table
    # A worker's warnings are kept in its outcome and counted once per run and kind.
    runs[0]["warnings"] = ["InfeasibleForce: a", "InfeasibleForce: b", "IdentificationRejected: c"]
    runs[1]["warnings"] = ["InfeasibleForce: a"]
    warned = SweepResult(scenario="paper", seed=0, safeguards=True, runs=runs)
    assert warned.summary()["warned_runs"] == {"IdentificationRejected": 1, "InfeasibleForce": 2}
    assert "InfeasibleForce in 2" in warned.table()
