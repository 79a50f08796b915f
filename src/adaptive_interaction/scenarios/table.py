"""The table task for any spatial arm: approach, press, slide, hold (``<arm>-table``)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..control import Gains, Phase
from ..errors import UnreachableTarget
from ..reference import TOOL_DOWN, ClosedLoopIK, LinearPath
from ..robot import Robot, load_robot
from ..simulation import Scenario
from ..simulation.surfaces import ContactPlane
from .registry import register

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
