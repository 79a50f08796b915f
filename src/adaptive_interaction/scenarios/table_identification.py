"""The two-phase table tasks: an unknown payload identified in free motion, then the table.

:func:`table_identification_scenario` builds one for any arm on a random exciting motion
(60 s); the registered ``<arm>-table-adaptive`` (Panda, UR5, Kinova, xArm7) replace it by
the arm's cached 15 s optimal motion and the log-Cholesky law
(:func:`~.fast_identification.fast_identification`)."""

from __future__ import annotations

import numpy as np

from ..control import Gains, Phase, adaptation_gain
from ..dynamics.information import information_matrix
from ..dynamics.regressor import Regressor
from ..errors import UnreachableTarget
from ..reference import ClosedLoopIK, ExcitingTrajectory
from ..robot import Robot, load_robot
from ..simulation import Scenario
from .fast_identification import fast_identification, tracking_weights
from .paper import EXCITATION_WINDOW
from .registry import description, register
from .table import table_scenario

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
#: Per-arm regularisation of the random-motion variant where the default is not the best
#: found (xArm7: 1e-2 gives a 2.8 % final estimate error, 3e-2 gives 5.7 %). The registered
#: 15 s scenarios use :data:`~.fast_identification.IDENTIFICATION_REGULARIZATION` (the same
#: 3e-2) for every arm.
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
    ``M_w = mean(Yᵀ (K_D + F)⁻¹ Y)``) for 60 s along a windowed sum of sines about a pose
    ``TABLE_CLEARANCE`` above the path start, checked to stay above the surface and inside
    the joint limits; then the table task. ``regularization`` defaults to the arm's
    :data:`TABLE_REGULARIZATION_PER_ARM`, else :data:`TABLE_REGULARIZATION`; ``name`` to
    ``<robot>-table-adaptive-random``.
    """
    base = table_scenario(robot)
    ik = ClosedLoopIK(robot, base.task.tool_orientation, posture=base.task.initial_guess)
    if base.task.initial_guess is None:  # pragma: no cover - table_scenario always sets it
        raise UnreachableTarget(0.0, base.task.path.start, 0.0, "no start pose for the table task")
    above = ik.solve(
        base.task.initial_guess, base.task.path.start + np.array([0.0, 0.0, TABLE_CLEARANCE])
    )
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
        if inside and min(heights) > base.task.contact.point[2] + 0.03:
            break
        amplitude *= 0.7
    else:  # pragma: no cover - every registered arm finds a motion
        raise UnreachableTarget(0.0, base.task.path.start, amplitude, "no safe exciting motion")
    # Weighted by (K_D + F)⁻¹: the tracking error that drives law (8) settles at
    # σ ≈ −(K_D + F)⁻¹ Y π̃, so with per-joint K_D this is the matrix that sets the speed of
    # each direction, and K_π = M_w / rate makes all excited directions converge at `rate`
    # [1/s] while the σ–π̃ loop stays slow against K_D / B_jj (stable at 1 kHz).
    information = information_matrix(regressor, samples, tracking_weights(base.gains, robot))
    return base.replace(
        name=name or f"{robot.name}-table-adaptive-random",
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
                TABLE_REGULARIZATION_PER_ARM.get(robot.name, TABLE_REGULARIZATION)
                if regularization is None
                else regularization,
            ),
            k_h=base.gains.k_h,
        ),
    )


def _register_table_identification(robot_name: str) -> None:
    name = f"{robot_name}-table-adaptive"

    @register(
        name,
        f"{robot_name}: unknown {TABLE_PAYLOAD:g} kg payload identified in 15 s of free motion "
        "(log-Cholesky law 8, then a least-squares fit), then the table task",
    )
    def factory() -> Scenario:
        return fast_identification(
            table_identification_scenario(load_robot(robot_name)),
            name,
            description(name),
            TABLE_ADAPTATION_RATE,
            weighted=True,
        )


for _robot_name in ("panda", "ur5", "kinova", "xarm7"):
    _register_table_identification(_robot_name)
