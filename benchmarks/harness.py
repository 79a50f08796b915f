"""Timing of the control step and its parts against Pinocchio's own primitives.

Every case is timed through the public API after a warm-up, in batches of ``batch`` calls
(so the timer's own cost, ~50 ns, is spread), and reported as the median, 95th and 99th
percentile of the per-call time over the batches, in microseconds. The *floor* of a scene
is one ``pin.computeJointTorqueRegressor`` call on the same robot and state, measured in
the same process; ratios are taken against it.

Used by ``adaptive-interaction bench`` and ``benchmarks/bench_step.py``.
"""

from __future__ import annotations

import dataclasses
import json
import platform
import time
import warnings
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from naive import NaiveController

from adaptive_interaction import scenarios
from adaptive_interaction.control import AdaptiveInteractionController, Gains, Phase
from adaptive_interaction.control.force_loop import ForceLoop
from adaptive_interaction.control.safeguards import Safeguards
from adaptive_interaction.dynamics.regressor import Regressor
from adaptive_interaction.errors import DivergingDamping, InvalidArgument, UnreachableTarget
from adaptive_interaction.estimation.observer import MomentumObserver
from adaptive_interaction.reference import ClosedLoopIK, InverseKinematics
from adaptive_interaction.robot import Robot, load_robot
from adaptive_interaction.simulation import PinocchioPlant as Plant
from adaptive_interaction.simulation import simulate
from adaptive_interaction.simulation.surfaces import ContactPlane

SCHEMA_VERSION = 1

# Every case steps one frozen state, so the gains' values change no cost; Gains()' K_D is not
# sized to the 7-DOF arms' wrists, which in a closed loop would diverge and which the
# controller's first step therefore warns about (DivergingDamping). Not a loop: not shown.
warnings.filterwarnings("ignore", category=DivergingDamping)


@dataclass(frozen=True)
class Timing:
    """Per-call time of one case [µs]."""

    scene: str
    case: str
    median: float
    p95: float
    p99: float
    ratio_to_regressor: float
    calls: int


def measure(function: Callable[[], object], repeats: int, batch: int = 10) -> np.ndarray:
    """Per-call times [µs] of ``function``, one value per batch of ``batch`` calls."""
    for _ in range(max(20, repeats // 10)):
        function()
    times = np.empty(repeats)
    clock = time.perf_counter_ns
    for i in range(repeats):
        start = clock()
        for _ in range(batch):
            function()
        times[i] = (clock() - start) / batch / 1e3
    return times


def chain_robot(n: int, seed: int = 0) -> Robot:
    """A synthetic serial arm of ``n`` revolute joints (alternating y and z axes, 0.1 m links,
    random physically valid inertias), to show how the cost grows with ``n``."""
    if not isinstance(n, int) or n < 1:
        raise InvalidArgument("n", "a number of joints >= 1", repr(n))
    rng = np.random.default_rng(seed)
    model = pin.Model()
    parent = 0
    placement = pin.SE3.Identity()
    for j in range(n):
        joint = pin.JointModelRY() if j % 2 == 0 else pin.JointModelRZ()
        parent = model.addJoint(parent, joint, placement, f"joint{j + 1}")
        mass = float(rng.uniform(0.5, 3.0))
        inertia = pin.Inertia.FromCylinder(mass, 0.03, 0.1)
        inertia.lever = np.array([0.05, 0.0, 0.0])
        model.appendBodyToJoint(parent, inertia, pin.SE3.Identity())
        model.addFrame(pin.Frame(f"link{j + 1}", parent, pin.SE3.Identity(), pin.FrameType.BODY))
        placement = pin.SE3(np.eye(3), np.array([0.1, 0.0, 0.0]))
    model.addFrame(pin.Frame("tip", parent, placement, pin.FrameType.OP_FRAME))
    model.damping = np.full(n, 0.1)
    tip = model.getFrameId("tip")
    return Robot(f"chain{n}", model, "tip", tip, reference_posture=pin.neutral(model))


def _state(robot: Robot, seed: int = 0) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    q = pin.neutral(robot.model)
    if robot.nq == robot.nv:
        q = q + rng.uniform(-0.5, 0.5, robot.nq)
    dq, dq_d, ddq_d = rng.normal(scale=0.3, size=(3, robot.nv))
    q_d = pin.integrate(robot.model, q, rng.normal(scale=0.01, size=robot.nv))
    return q, dq, q_d, dq_d, ddq_d


def _plant_step(plant: Plant, q: np.ndarray, dq: np.ndarray, tau: np.ndarray, dt: float) -> None:
    plant.reset(q, dq)
    plant.step(tau, dt)


def scene_cases(robot: Robot) -> dict[str, Callable[[], object]]:
    """The cases timed for one robot: the floor, the parts and the whole step."""
    model, data = robot.model, robot.model.createData()
    q, dq, q_d, dq_d, ddq_d = _state(robot)
    regressor = Regressor(robot)
    Y = np.zeros((robot.nv, regressor.n_params))
    # Slow parameter adaptation: every call steps the same frozen state, so law (8)
    # integrates one constant gradient; with Table 3's K_π = 1 the log-Cholesky θ overflowed
    # after 3500–5000 calls (exp of a growing coordinate). A step's cost does not depend on
    # the gain's value.
    gains = Gains(k_pi=1e6)
    controllers = {
        phase: AdaptiveInteractionController(regressor, gains=gains, phase=phase)
        for phase in (Phase.FREE, Phase.CONTACT, Phase.FIXED)
    }
    naive = NaiveController(regressor, gains)
    base_regressor = Regressor(robot, base=True)
    base_free = AdaptiveInteractionController(base_regressor, gains=gains, phase=Phase.FREE)
    consistent = AdaptiveInteractionController(
        regressor, gains=gains, phase=Phase.FREE, parametrization="log-cholesky"
    )
    # Every safeguard on (box, force ball, leakage, torque limits), limits set so that this
    # state does not saturate (a saturated step also recomputes the torque).
    guard = dataclasses.replace(
        Safeguards.recommended(regressor, leakage=1e-3, torque_limits=False), torque_limit=1e4
    )
    guarded = AdaptiveInteractionController(
        regressor, gains=gains, phase=Phase.FREE, safeguards=guard
    )
    observer = MomentumObserver(robot)
    observer.reset(q, dq)
    frame = robot.tip_frame_id
    contact = ContactPlane((0, 0, -1), (0, 0, -10.0), 1000.0)
    plant = Plant(robot, contact)
    plant.reset(q, dq)
    tau = np.zeros(robot.nv)
    loop = ForceLoop(contact.normal, 5.0, 0.004, 0.02)
    h_hat, h_rate = np.array([0.0, 0, 4.0, 0, 0, 0]), np.zeros(6)
    dt = 1e-3
    cases: dict[str, Callable[[], object]] = {
        "floor: computeJointTorqueRegressor": lambda: pin.computeJointTorqueRegressor(
            model, data, q, dq, ddq_d
        ),
        "floor: rnea": lambda: pin.rnea(model, data, q, dq, ddq_d),
        "floor: frame Jacobian": lambda: pin.computeFrameJacobian(
            model, data, q, frame, pin.LOCAL_WORLD_ALIGNED
        ),
        "regressor (Slotine-Li)": lambda: regressor(q, dq, dq_d, ddq_d, out=Y),
        "regressor, unchecked evaluate": lambda: regressor.evaluate(q, dq, dq_d, ddq_d, Y),
        "step free (law 8)": lambda: controllers[Phase.FREE].step(q, dq, q_d, dq_d, ddq_d, dt),
        "step contact (law 15)": lambda: controllers[Phase.CONTACT].step(
            q, dq, q_d, dq_d, ddq_d, dt
        ),
        "step fixed": lambda: controllers[Phase.FIXED].step(q, dq, q_d, dq_d, ddq_d, dt),
        "step free, base parameters": lambda: base_free.step(q, dq, q_d, dq_d, ddq_d, dt),
        "step free, log-Cholesky": lambda: consistent.step(q, dq, q_d, dq_d, ddq_d, dt),
        "step free, safeguards": lambda: guarded.step(q, dq, q_d, dq_d, ddq_d, dt),
        "momentum observer update": lambda: observer.update(q, dq, tau, dt),
        "naive step free (baseline)": lambda: naive.step(q, dq, q_d, dq_d, ddq_d, dt),
        "force loop update": lambda: loop.update(h_hat, h_rate, dt),
        "plant step (RK4)": lambda: _plant_step(plant, q, dq, tau, dt),
    }
    v3, a3 = np.zeros(3), np.zeros(3)
    axes = tuple(i for i, c in enumerate(("fx", "fy", "fz")) if c in robot.wrench)
    if robot.nq == robot.nv and len(axes) == robot.nv:
        ik = InverseKinematics(robot, axes)
        target = ik.tip_position(q)
        cases["reference (IK) step"] = lambda: ik.joint_reference(q, target, v3, a3)
    elif robot.nv >= 6:
        data_ik = robot.model.createData()
        pin.framesForwardKinematics(robot.model, data_ik, q)
        pose = data_ik.oMf[frame]
        clik = ClosedLoopIK(robot, pose.rotation.copy(), posture=q)
        clik.reset(q)
        target = pose.translation.copy()
        try:
            clik.track(target, v3, a3, dt)
            cases["reference (CLIK) step"] = lambda: clik.track(target, v3, a3, dt)
        except UnreachableTarget:
            pass  # the benchmark state is singular for this arm (Kinova's neutral pose)
    return cases


def benchmark_scene(name: str, robot: Robot, repeats: int, batch: int = 10) -> list[Timing]:
    """Time every case of one robot."""
    cases = scene_cases(robot)
    results: dict[str, np.ndarray] = {}
    for case, function in cases.items():
        results[case] = measure(function, repeats, batch)
    floor = float(np.median(results["floor: computeJointTorqueRegressor"]))
    return [
        Timing(
            scene=name,
            case=case,
            median=float(np.median(times)),
            p95=float(np.percentile(times, 95)),
            p99=float(np.percentile(times, 99)),
            ratio_to_regressor=float(np.median(times)) / floor,
            calls=repeats * batch,
        )
        for case, times in results.items()
    ]


#: The standard scenes: robot names (loaded by :func:`load_robot`) or ``chainN``.
STANDARD_SCENES: tuple[str, ...] = ("paper_2dof", "ur5", "panda", "xarm7")
CHAIN_SIZES: tuple[int, ...] = (2, 4, 7, 10, 15, 20, 30)


def scene_robot(name: str) -> Robot:
    """The robot of a scene name (a robot name, or ``chainN``)."""
    if name.startswith("chain") and name[5:].isdigit():
        return chain_robot(int(name[5:]))
    return load_robot(name)


def scenario_real_time_factor(name: str = "paper", runs: int = 1) -> dict[str, float]:
    """Simulated time over wall time of a whole registered scenario (the median of ``runs``
    runs, and the slowest)."""
    scenario = scenarios.get(name)
    walls = []
    for _ in range(runs):
        start = time.perf_counter()
        simulate(scenario)
        walls.append(time.perf_counter() - start)
    wall = float(np.median(walls))
    return {
        "simulated": scenario.duration,
        "wall": wall,
        "real_time_factor": scenario.duration / wall,
        "slowest_real_time_factor": scenario.duration / max(walls),
        "runs": runs,
    }


def campaign_time(name: str = "paper", runs: int = 200, workers: int = 2) -> dict[str, Any]:
    """Wall time [s] of a ``runs``-variant campaign (:func:`~adaptive_interaction.analysis.
    sweep.sweep`, with its default safeguards) on a pool of ``workers`` processes, the
    pool's start-up included."""
    from adaptive_interaction.analysis.sweep import sweep

    start = time.perf_counter()
    result = sweep(name, runs, max_workers=workers)
    wall = time.perf_counter() - start
    return {
        "scenario": name,
        "runs": runs,
        "workers": workers,
        "wall": wall,
        "per_run": wall * workers / runs,
        "diverged": result.diverged,
    }


#: The rows with a speed target: case, target ratio to one ``computeJointTorqueRegressor``.
TARGETS: tuple[tuple[str, float], ...] = (
    ("regressor (Slotine-Li)", 2.5),
    ("step free (law 8)", 3.5),
    ("step contact (law 15)", 2.2),
    ("step free, log-Cholesky", 8.0),
    ("step free, safeguards", 5.0),
)


def machine() -> dict[str, Any]:
    """What the numbers were measured on."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "cpu": cpu,
        "python": platform.python_version(),
        "pinocchio": pin.__version__,
        "numpy": np.__version__,
    }


def run(
    scenes: Iterable[str],
    repeats: int = 300,
    batch: int = 10,
    with_scenario: bool = True,
    scenario_runs: int = 3,
    campaign_runs: int = 0,
) -> dict[str, Any]:
    """Benchmark ``scenes``; return a JSON-ready report (schema ``SCHEMA_VERSION``), with
    the paper scenario's real-time factor (median of ``scenario_runs``) and, if
    ``campaign_runs`` > 0, the wall time of a campaign of that many runs on 2 workers."""
    timings: list[Timing] = []
    for name in scenes:
        timings.extend(benchmark_scene(name, scene_robot(name), repeats, batch))
    report: dict[str, Any] = {
        "schema": SCHEMA_VERSION,
        "machine": machine(),
        "repeats": repeats,
        "batch": batch,
        "timings": [asdict(t) for t in timings],
    }
    if with_scenario:
        report["scenario"] = {"paper": scenario_real_time_factor("paper", scenario_runs)}
    if campaign_runs > 0:
        report["campaign"] = campaign_time("paper", campaign_runs, workers=2)
    return report


def format_table(report: dict[str, Any]) -> str:
    """The report as an aligned text table."""
    lines = [
        f"machine: {report['machine']['cpu']}, Python {report['machine']['python']}, "
        f"pinocchio {report['machine']['pinocchio']}",
        f"{'scene':12s} {'case':36s} {'median µs':>10s} {'p95 µs':>9s} {'p99 µs':>9s} "
        f"{'× regressor':>12s}",
    ]
    for t in report["timings"]:
        lines.append(
            f"{t['scene']:12s} {t['case']:36s} {t['median']:10.2f} {t['p95']:9.2f} "
            f"{t['p99']:9.2f} {t['ratio_to_regressor']:12.2f}"
        )
    lines += target_table(report)
    for name, values in report.get("scenario", {}).items():
        lines.append(
            f"scenario {name}: {values['simulated']:.1f} s simulated in {values['wall']:.2f} s "
            f"wall = {values['real_time_factor']:.1f}× real time (target >= 25×)"
        )
    campaign = report.get("campaign")
    if campaign:
        lines.append(
            f"campaign {campaign['scenario']}: {campaign['runs']} runs on {campaign['workers']} "
            f"processes in {campaign['wall']:.1f} s ({campaign['per_run']:.2f} s a run and "
            f"core; target < 60 s), {campaign['diverged']} diverged"
        )
    return "\n".join(lines)


def target_table(report: dict[str, Any]) -> list[str]:
    """The rows of :data:`TARGETS` per scene: median and p95 [µs], ratio, target, met."""
    rows = {(t["scene"], t["case"]): t for t in report["timings"]}
    scenes = list(dict.fromkeys(t["scene"] for t in report["timings"]))
    lines = ["", "speed targets (ratio to one computeJointTorqueRegressor):"]
    for scene in scenes:
        for case, target in TARGETS:
            t = rows.get((scene, case))
            if t is None:
                continue
            met = "met" if t["ratio_to_regressor"] <= target else "not met"
            lines.append(
                f"  {scene:12s} {case:30s} {t['median']:8.2f} µs (p95 {t['p95']:7.2f}) "
                f"= {t['ratio_to_regressor']:5.2f}×  target <= {target:g}×  {met}"
            )
    return lines


def compare(before: dict[str, Any], after: dict[str, Any]) -> str:
    """Median per case of two reports, with the change in percent."""
    old = {(t["scene"], t["case"]): t["median"] for t in before["timings"]}
    lines = [f"{'scene':12s} {'case':36s} {'before µs':>10s} {'after µs':>10s} {'change':>8s}"]
    for t in after["timings"]:
        key = (t["scene"], t["case"])
        if key in old:
            change = 100.0 * (t["median"] - old[key]) / old[key]
            lines.append(
                f"{key[0]:12s} {key[1]:36s} {old[key]:10.2f} {t['median']:10.2f} {change:+7.1f}%"
            )
    return "\n".join(lines)


def save(report: dict[str, Any], path: str | Path) -> None:
    """Write a report as JSON."""
    Path(path).write_text(json.dumps(report, indent=2) + "\n")


def load(path: str | Path) -> dict[str, Any]:
    """Read a report written by :func:`save`."""
    try:
        report = json.loads(Path(path).read_text())
    except (OSError, ValueError) as error:
        raise InvalidArgument(str(path), "a readable JSON benchmark report", str(error)) from error
    if not isinstance(report, dict) or report.get("schema") != SCHEMA_VERSION:
        raise InvalidArgument(
            str(path),
            f"a benchmark report of schema {SCHEMA_VERSION}",
            report.get("schema") if isinstance(report, dict) else type(report).__name__,
        )
    return report
