"""Registered experiments: ``get(name)`` builds one, ``names()`` lists them.

``paper``
    The paper's simulation (Section 4): the bundled 2-DOF arm, ``π`` known, law (15), a
    linear path along a horizontal surface, force loop (19) to 0.8 N.
``paper-adaptive``
    The full method: the simulated arm carries a 0.5 kg payload the controller does not
    know; a free-motion phase with an exciting trajectory identifies it with law (8), then
    the paper's contact task runs with law (15).

Choices the paper leaves open, for both (stated here and in the README):

* contact surface: the horizontal plane ``z = −0.30 m`` below the shoulder, normal
  ``n = (0, 0, −1)`` (into the surface), stiffness ``k = 1000 N/m`` (a stiff rubber pad):
  the 0.8 N set point is then reached at 0.8 mm penetration;
* path: from ``x = 0.25 m`` to ``x = 0.45 m``, 3 mm above the undeformed surface (the force
  loop brings the tip into contact), quintic timing over 3 s after a 1.5 s wait, then a
  1.5 s hold so the last second is at rest;
* force-loop gain ``k_f = 0.004 m/(N s)``: with ``k`` it sets a 0.25 s force time constant,
  slower than the estimator (``K_h``) and the inner loop (``Λ``, ``K_D``) so the loops do
  not fight; shift bounded to 2 cm;
* control at 1 kHz, plant integrated by RK4 at the same rate with the torque held.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin

from .control import Gains, Phase, adaptation_gain
from .dynamics.regressor import Regressor
from .errors import ScenarioNotFound, UnreachableTarget
from .reference import TOOL_DOWN, ClosedLoopIK, ExcitingTrajectory, LinearPath
from .robot import Robot, load_robot
from .simulation import Scenario
from .simulation.surfaces import ContactPlane

ScenarioFactory = Callable[[], Scenario]

_REGISTRY: dict[str, tuple[ScenarioFactory, str]] = {}

#: Paper Table 3 gains (``K_πa`` of Table 3 is 2×2: the wrench block ``K_h``).
PAPER_GAINS = Gains.paper()


def register(name: str, description: str) -> Callable[[ScenarioFactory], ScenarioFactory]:
    """Decorator registering a scenario factory under ``name``."""

    def decorator(factory: ScenarioFactory) -> ScenarioFactory:
        _REGISTRY[name] = (factory, description)
        return factory

    return decorator


def names() -> tuple[str, ...]:
    """Registered scenario names."""
    return tuple(_REGISTRY)


def describe() -> dict[str, str]:
    """Registered scenario names with their one-line descriptions."""
    return {name: description for name, (_, description) in _REGISTRY.items()}


def get(name: str) -> Scenario:
    """Build the scenario registered as ``name``.

    Raises:
        ScenarioNotFound: ``name`` is not registered (the message lists the names).
    """
    if not isinstance(name, str) or name not in _REGISTRY:
        raise ScenarioNotFound(str(name), names())
    return _REGISTRY[name][0]()


def _paper_surface() -> ContactPlane:
    return ContactPlane(normal=(0.0, 0.0, -1.0), point=(0.0, 0.0, -0.30), stiffness=1000.0)


def _paper_path() -> LinearPath:
    height = -0.30 + 0.003
    return LinearPath(start=(0.25, 0.0, height), end=(0.45, 0.0, height), duration=3.0, delay=1.5)


@register("paper", "The paper's experiment: 2-DOF arm, known model, law (15), force loop to 0.8 N")
def paper() -> Scenario:
    """The paper's simulation (Section 4, Figs. 2–5)."""
    robot = load_robot("paper_2dof")
    return Scenario.of(
        name="paper",
        description=_REGISTRY["paper"][1],
        robot=robot,
        gains=PAPER_GAINS,
        contact=_paper_surface(),
        desired_force=0.8,
        path=_paper_path(),
        task_duration=6.0,
        force_gain=0.004,
        max_shift=0.02,
        task_phase=Phase.CONTACT,
        initial_guess=np.array([-0.2, -1.8]),
    )


#: Centre posture of the paper arm's identification motion. With the excitation below
#: the tip stays at least 3.5 cm above the surface (checked by the tests).
PAPER_FREE_POSTURE = (0.7, -1.6)

#: Exciting motion of ``paper-adaptive``: picked by a search over seeds, amplitudes and
#: frequencies (20 s windows) for the largest smallest eigenvalue of the column-normalised
#: information matrix ``∫ Yᵀ Y dt`` on the identifiable subspace (eq. 12); stretched to 120 s.
PAPER_EXCITATION: dict[str, Any] = {
    "duration": 120.0,
    "amplitude": 0.8,
    "base_frequency": 1.0,
    "harmonics": 2,
    "seed": 1,
}

#: Window of the excitation monitor of the two-phase scenarios [s]: a few periods of the
#: exciting motion's slowest sine (1 rad/s), so a stretch that stops exciting shows.
EXCITATION_WINDOW = 10.0

#: Adaptation speed of ``paper-adaptive``: ``K_π = M / rate`` with ``M`` the information
#: matrix of the exciting motion (:func:`~adaptive_interaction.control.gains.adaptation_gain`),
#: so every excited direction converges at about ``rate / K_D = 1.5 /s``.
PAPER_ADAPTATION_RATE = 15.0


def _paper_identification(free_phase: Phase, name: str) -> Scenario:
    base = paper()
    plant = base.robot.with_payload(0.5, center=(0.03, 0.0, 0.0))
    free = ExcitingTrajectory.random(np.array(PAPER_FREE_POSTURE), **PAPER_EXCITATION)
    information = Regressor(base.robot).information_matrix(
        free.sample(t) for t in np.linspace(0.0, free.duration, 2000)
    )
    k_pi = adaptation_gain(information, PAPER_ADAPTATION_RATE)
    return base.replace(
        name=name,
        description=_REGISTRY[name][1],
        plant_robot=plant,
        free_motion=free,
        approach_duration=2.0,
        settle_duration=1.0,
        free_phase=free_phase,
        gains=Gains(k_d=10.0, lam=10.0, k_pi=k_pi, k_h=5e-4),
        excitation_window=EXCITATION_WINDOW,
    )


@register(
    "paper-adaptive",
    "Unknown 0.5 kg payload: identified in free motion (law 8, h=0 known), then the paper's task",
)
def paper_adaptive() -> Scenario:
    """The full method: identify an unknown payload in free motion, then the contact task.

    The free phase runs law (8) on ``π̂`` with ``ĥ`` held at zero (``Phase.IDENTIFY``): in
    free space ``h = 0`` is known, and adapting ``ĥ`` too lets it absorb the payload's
    weight (see ``paper-adaptive-law8``).
    """
    return _paper_identification(Phase.IDENTIFY, "paper-adaptive")


@register(
    "paper-adaptive-law8",
    "As paper-adaptive, but the free phase adapts the wrench too (law 8 as printed)",
)
def paper_adaptive_law8() -> Scenario:
    """Comparison: law (8) with the wrench block adapting during free motion."""
    return _paper_identification(Phase.FREE, "paper-adaptive-law8")


@register(
    "paper-skip-identification",
    "Unknown 0.5 kg payload and no free phase: the force estimate absorbs the model error",
)
def paper_skip_identification() -> Scenario:
    """Comparison: the paper's task with the payload unknown and not identified."""
    base = paper()
    return base.replace(
        name="paper-skip-identification",
        description=_REGISTRY["paper-skip-identification"][1],
        plant_robot=base.robot.with_payload(0.5, center=(0.03, 0.0, 0.0)),
    )


def variants(scenario: Scenario) -> dict[str, Scenario]:
    """Comparison runs shown beside a scenario in figures and metrics (may be empty)."""
    if scenario.name == "paper-adaptive":
        return {
            "law (8) with wrench": paper_adaptive_law8(),
            "no free phase": paper_skip_identification(),
        }
    return {}


# ---------------------------------------------------------------------- spatial arms
#: Large-arm table task: desired force [N], surface stiffness [N/m] (1 mm at 5 N), force
#: time constant [s] (k_f = 1 / (τ k)), tip start height above the surface [m] and the
#: sliding stroke [m].
TABLE_FORCE = 5.0
TABLE_STIFFNESS = 5000.0
#: Force loop of the table tasks, rate-damped (:class:`~.control.ForceLoop`):
#: ``k_f = TABLE_FORCE_BANDWIDTH · TABLE_FORCE_RATE / k`` and ``k_v = TABLE_FORCE_RATE / k``
#: at the nominal stiffness ``k``. The pole ``k' k_f / (1 + k' k_v)`` on a surface of
#: stiffness ``k'`` is then 6 /s at ``k' = k`` (time constant 0.17 s), 1.1 /s at 0.1 k and
#: never above ``TABLE_FORCE_BANDWIDTH`` = 12 /s however stiff the surface: measured on the
#: Panda, UR5, Kinova and xArm7 tables from 0.1× to 20× the nominal stiffness, the hold
#: error stays below 0.05 % (xArm7 at 0.1×: 1.2 %, its stiction). ``k_v k = 2`` or more
#: made the 20× surface oscillate (the rate feedback acts through the estimator, law 15).
TABLE_FORCE_BANDWIDTH = 12.0
TABLE_FORCE_RATE = 1.0
TABLE_GAP = 0.003
TABLE_STROKE = 0.15
#: Gains of the large-arm tasks. K_D is set per joint to ``TABLE_DAMPING_RATE · B_jj`` at
#: the start pose: light wrists (B_jj ~ 1e-4 kg m² on the xArm7) would make a uniform
#: K_D = 10 unstable at 1 kHz (K_D dt / B_jj ≫ 2). Λ as in the paper; K_h = 1e-3.
TABLE_DAMPING_RATE = 20.0
TABLE_LAMBDA = 10.0
TABLE_WRENCH_GAIN = 1e-3


def inertia_scaled_gains(robot: Robot, q: np.ndarray, rate: float = TABLE_DAMPING_RATE) -> Gains:
    """Gains with ``K_D = rate · diag(B(q))`` (so ``K_D / B_jj`` is the same on every joint)."""
    B = pin.crba(robot.model, robot.model.createData(), q)
    return Gains(k_d=rate * np.diag(B).copy(), lam=TABLE_LAMBDA, k_pi=1.0, k_h=TABLE_WRENCH_GAIN)


#: Tool orientations tried, in order: the tool's z axis down (most URDF tool frames), then
#: its x axis down (e.g. the Z1's gripper).
TOOL_DOWN_ORIENTATIONS = (TOOL_DOWN, np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]))


def _candidate_starts(robot: Robot) -> list[np.ndarray]:
    """Tool positions in front of the arm to try, nearest to its reference pose first."""
    posture = robot.reference_posture
    tip = ClosedLoopIK(robot).tip_position(posture)
    radial = (
        tip[:2] / np.linalg.norm(tip[:2]) if np.linalg.norm(tip[:2]) > 0.15 else np.array([1.0, 0])
    )
    starts = []
    for radius in (0.45, 0.4, 0.5, 0.35, 0.55, 0.3, 0.6, 0.25):
        for height in (tip[2] - 0.1, tip[2] - 0.2, tip[2], tip[2] - 0.3, 0.1, 0.2, 0.3, 0.0):
            starts.append(np.array([radius * radial[0], radius * radial[1], height]))
    return starts


def _initial_guesses(robot: Robot) -> list[np.ndarray]:
    """The reference posture, then the middle of the joint ranges (arms whose reference
    posture sits on its joint limits, like the Z1's folded zero pose)."""
    model = robot.model
    middle = robot.reference_posture.copy()
    for j in range(1, model.njoints):
        joint = model.joints[j]
        lower, upper = model.lowerPositionLimit[joint.idx_q], model.upperPositionLimit[joint.idx_q]
        if joint.nq == 1 and upper - lower < 1e9:
            middle[joint.idx_q] = 0.5 * (lower + upper)
    return [robot.reference_posture, middle]


def table_scenario(
    robot: Robot,
    name: str | None = None,
    desired_force: float = TABLE_FORCE,
    stiffness: float = TABLE_STIFFNESS,
    gains: Gains | None = None,
) -> Scenario:
    """A table-contact task for any spatial arm: approach, press, slide, hold.

    The tool points straight down (:data:`~.clik.TOOL_DOWN`) and starts
    ``TABLE_GAP`` above a horizontal surface placed reachably in front of the arm; the
    force loop presses to ``desired_force`` and the tool slides ``TABLE_STROKE`` sideways
    (perpendicular to the reach direction). The start is the first candidate (nearest to
    the robot's reference pose) from which the whole stroke is reachable within the joint
    limits with the tool held down.

    Raises:
        UnreachableTarget: No candidate start works for this arm.
    """
    last_error: UnreachableTarget | None = None
    found = None
    for orientation in TOOL_DOWN_ORIENTATIONS:
        ik = ClosedLoopIK(robot, orientation)
        for start in _candidate_starts(robot):
            radial = np.array([start[0], start[1], 0.0]) / np.linalg.norm(start[:2])
            side = np.cross([0.0, 0.0, 1.0], radial)
            begin, end = start - 0.5 * TABLE_STROKE * side, start + 0.5 * TABLE_STROKE * side
            for guess in _initial_guesses(robot):
                try:
                    q = ik.solve(guess, begin)
                    for s in np.linspace(0.0, 1.0, 7):
                        q = ik.solve(q, begin + s * (end - begin))
                    found = (orientation, begin, end, ik.solve(q, begin))
                    break
                except UnreachableTarget as error:
                    last_error = error
            if found is not None:
                break
        if found is not None:
            break
    if found is None:
        assert last_error is not None
        raise last_error
    orientation, begin, end, q_start = found
    surface = ContactPlane(
        normal=(0.0, 0.0, -1.0), point=(0.0, 0.0, begin[2] - TABLE_GAP), stiffness=stiffness
    )
    return Scenario.of(
        name=name or f"{robot.name}-table",
        description=f"{robot.name}: press {desired_force:g} N on a table and slide",
        robot=robot,
        gains=inertia_scaled_gains(robot, q_start) if gains is None else gains,
        contact=surface,
        desired_force=desired_force,
        path=LinearPath(begin, end, duration=3.0, delay=1.5),
        task_duration=7.5,
        force_gain=TABLE_FORCE_BANDWIDTH * TABLE_FORCE_RATE / stiffness,
        max_shift=0.02,
        task_phase=Phase.CONTACT,
        initial_guess=q_start,
        tool_orientation=orientation,
        integrator="implicit-euler",
        physics_substeps=4,
        force_rate_gain=TABLE_FORCE_RATE / stiffness,
    )


def _register_table(robot_name: str) -> None:
    name = f"{robot_name}-table"

    @register(name, f"{robot_name}: tool down, press {TABLE_FORCE:g} N on a table, slide 15 cm")
    def factory() -> Scenario:
        return table_scenario(load_robot(robot_name), name=name)


for _robot_name in ("panda", "ur5", "kinova", "xarm7"):
    _register_table(_robot_name)


# ---------------------------------------------------------------------- two-phase variants
#: Unknown payload of the two-phase large-arm variants [kg] and its centre in the tool
#: frame [m].
TABLE_PAYLOAD = 1.0
TABLE_PAYLOAD_CENTER = (0.0, 0.0, 0.05)
#: Identification motion of the large arms: about a pose 15 cm above the path start.
TABLE_EXCITATION: dict[str, float] = {
    "duration": 60.0,
    "amplitude": 0.3,
    "base_frequency": 1.0,
    "harmonics": 2,
}
TABLE_CLEARANCE = 0.15
#: Convergence rate of every excited direction of law (8) in the large-arm variants [1/s]
#: (1.5 /s diverged on the Panda's light wrist).
TABLE_ADAPTATION_RATE = 0.5
#: Relative floor on the normalised information matrix in ``K_π``: directions excited less
#: than this adapt proportionally slower. At 1e-4 the Kinova's and the xArm7's weakly
#: excited directions drifted to non-physical inertias (negative rotational inertia about
#: the centre of mass) and the contact task diverged; 3e-2 keeps them near the URDF.
TABLE_REGULARIZATION = 3e-2
#: Per-arm regularisation where the default is not the best found (xArm7: 1e-2 gives a
#: 2.8 % final estimate error, 3e-2 gives 5.7 %).
TABLE_REGULARIZATION_PER_ARM = {"xarm7": 1e-2}


def table_identification_scenario(
    robot: Robot,
    name: str | None = None,
    seed: int = 0,
    rate: float | None = None,
    regularization: float | None = None,
) -> Scenario:
    """:func:`table_scenario` with an unknown payload identified in free motion first.

    The plant carries ``TABLE_PAYLOAD`` at the tool; the controller starts from the URDF.
    The free phase runs law (8) on ``π̂`` (``Phase.IDENTIFY``, ``K_π = M_w / 0.5`` with
    ``M_w = mean(Yᵀ (K_D + F)⁻¹ Y)``) along a
    windowed sum of sines about a pose ``TABLE_CLEARANCE`` above the path start, checked
    to stay above the surface and inside the joint limits; then the table task.
    """
    base = table_scenario(robot)
    ik = ClosedLoopIK(robot, base.tool_orientation, posture=base.initial_guess)
    assert base.initial_guess is not None
    above = ik.solve(base.initial_guess, base.path.start + np.array([0.0, 0.0, TABLE_CLEARANCE]))
    regressor = Regressor(robot)
    limits = [
        (robot.model.joints[j].idx_q)
        for j in range(1, robot.model.njoints)
        if robot.model.joints[j].nq == 1
    ]
    lower, upper = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    amplitude = float(TABLE_EXCITATION["amplitude"])
    for _ in range(6):
        free = ExcitingTrajectory.random(
            above,
            duration=float(TABLE_EXCITATION["duration"]),
            amplitude=amplitude,
            base_frequency=float(TABLE_EXCITATION["base_frequency"]),
            harmonics=int(TABLE_EXCITATION["harmonics"]),
            seed=seed,
            model=None if robot.nq == robot.nv else robot.model,
        )
        samples = [free.sample(t) for t in np.linspace(0.0, free.duration, 3000)]
        heights = [ik.tip_position(q)[2] for q, _, _ in samples[::5]]
        inside = all(lower[i] <= q[i] <= upper[i] for q, _, _ in samples[::5] for i in limits)
        if inside and min(heights) > base.contact.point[2] + 0.03:
            break
        amplitude *= 0.7
    else:  # pragma: no cover - every registered arm finds a motion
        raise UnreachableTarget(0.0, base.path.start, amplitude, "no safe exciting motion")
    # Weighted by (K_D + F)⁻¹: the tracking error that drives law (8) settles at
    # σ ≈ −(K_D + F)⁻¹ Y π̃, so with per-joint K_D this is the matrix that sets the speed of
    # each direction, and K_π = M_w / rate makes all excited directions converge at `rate`
    # [1/s] while the σ–π̃ loop stays slow against K_D / B_jj (stable at 1 kHz).
    weights = 1.0 / (np.broadcast_to(base.gains.k_d, (robot.nv,)) + robot.model.damping)
    information = regressor.information_matrix(samples, weights)
    return base.replace(
        name=name or f"{robot.name}-table-adaptive",
        description=f"{robot.name}: unknown {TABLE_PAYLOAD:g} kg payload, identified, then table",
        plant_robot=robot.with_payload(TABLE_PAYLOAD, center=TABLE_PAYLOAD_CENTER),
        free_motion=free,
        approach_duration=3.0,
        settle_duration=1.0,
        free_phase=Phase.IDENTIFY,
        excitation_window=EXCITATION_WINDOW,
        gains=Gains(
            k_d=base.gains.k_d,
            lam=base.gains.lam,
            k_pi=adaptation_gain(
                information,
                TABLE_ADAPTATION_RATE if rate is None else rate,
                TABLE_REGULARIZATION if regularization is None else regularization,
            ),
            k_h=base.gains.k_h,
        ),
    )


def _register_table_identification(robot_name: str) -> None:
    name = f"{robot_name}-table-adaptive"

    @register(
        name,
        f"{robot_name}: unknown {TABLE_PAYLOAD:g} kg payload identified in free motion, "
        "then the table task",
    )
    def factory() -> Scenario:
        return table_identification_scenario(
            load_robot(robot_name),
            name=name,
            regularization=TABLE_REGULARIZATION_PER_ARM.get(robot_name),
        )


for _robot_name in ("panda", "ur5", "kinova", "xarm7"):
    _register_table_identification(_robot_name)
