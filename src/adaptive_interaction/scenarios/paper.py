"""The paper's experiments on its 2-DOF arm.

``paper``
    The paper's simulation (Section 4): the bundled 2-DOF arm, ``π`` known, law (15), a
    linear path along a horizontal surface, force loop (19) to 0.8 N.
``paper-adaptive``
    The full method: the simulated arm carries a 0.5 kg payload the controller does not
    know; 15 s of optimal exciting motion identify it with the log-Cholesky law (8) and a
    least-squares fit as the motion ends, then the paper's contact task runs with law (15).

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

from typing import Any

import numpy as np

from ..control import Gains, Phase, adaptation_gain
from ..dynamics.information import information_matrix
from ..dynamics.regressor import Regressor
from ..reference import ExcitingTrajectory, LinearPath
from ..robot import load_robot
from ..simulation import Scenario
from ..simulation.surfaces import ContactPlane
from .fast_identification import fast_identification
from .registry import description, register

#: Paper Table 3 gains (``K_πa`` of Table 3 is 2×2: the wrench block ``K_h``).
PAPER_GAINS = Gains.paper()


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
        description=description("paper"),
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


def paper_identification_random(free_phase: Phase = Phase.IDENTIFY) -> Scenario:
    """The two-phase paper task on the random 120 s exciting motion (not registered).

    What ``paper-adaptive`` ran before issue #16 and what its 15 s optimal motion is compared
    with: the plant carries a 0.5 kg payload the controller does not know; law (8) with the
    Euclidean parametrisation along :data:`PAPER_EXCITATION`, ``K_π`` from its information
    matrix at :data:`PAPER_ADAPTATION_RATE`; then the paper's contact task.

    Args:
        free_phase: ``Phase.IDENTIFY`` (``ĥ`` held at zero: ``h = 0`` is known in free
            space) or ``Phase.FREE`` (law (8) as printed, ``ĥ`` adapting too).
    """
    base = paper()
    plant = base.robot.with_payload(0.5, center=(0.03, 0.0, 0.0))
    free = ExcitingTrajectory.random(np.array(PAPER_FREE_POSTURE), **PAPER_EXCITATION)
    information = information_matrix(
        Regressor(base.robot), [free.sample(t) for t in np.linspace(0.0, free.duration, 2000)]
    )
    k_pi = adaptation_gain(information, PAPER_ADAPTATION_RATE)
    law8 = "-law8" if free_phase is Phase.FREE else ""
    return base.replace(
        name=f"paper-adaptive{law8}-random",
        description=f"Unknown 0.5 kg payload, {PAPER_EXCITATION['duration']:g} s of random "
        f"exciting motion (law 8{', wrench adapting' if law8 else ''}), then the paper's task",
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
    "Unknown 0.5 kg payload: identified in 15 s of free motion (log-Cholesky law 8 with h=0 "
    "known, then a least-squares fit), then the paper's task",
)
def paper_adaptive() -> Scenario:
    """The full method: identify an unknown payload in free motion, then the contact task.

    The free phase runs the log-Cholesky law (8) on ``π̂`` with ``ĥ`` held at zero
    (``Phase.IDENTIFY``: in free space ``h = 0`` is known, and adapting ``ĥ`` too lets it
    absorb the payload's weight, see ``paper-adaptive-law8``) along the cached 15 s optimal
    motion; as it ends, ``π̂`` becomes the physical least-squares fit of the recorded free
    motion (:func:`~.fast_identification.fast_identification`).
    """
    return fast_identification(
        paper_identification_random(Phase.IDENTIFY),
        "paper-adaptive",
        description("paper-adaptive"),
        PAPER_ADAPTATION_RATE,
    )


@register(
    "paper-adaptive-law8",
    "As paper-adaptive, but the free phase adapts the wrench too (law 8 as printed, no fit)",
)
def paper_adaptive_law8() -> Scenario:
    """Comparison: law (8) with the wrench block adapting during the same free motion.

    No least-squares fit at the end of the motion: the fit assumes ``h = 0`` in free space,
    the knowledge law (8) as printed does not use.
    """
    return fast_identification(
        paper_identification_random(Phase.FREE),
        "paper-adaptive",
        description("paper-adaptive-law8"),
        PAPER_ADAPTATION_RATE,
    ).replace(name="paper-adaptive-law8", batch_fit=False)


@register(
    "paper-skip-identification",
    "Unknown 0.5 kg payload and no free phase: the force estimate absorbs the model error",
)
def paper_skip_identification() -> Scenario:
    """Comparison: the paper's task with the payload unknown and not identified."""
    base = paper()
    return base.replace(
        name="paper-skip-identification",
        description=description("paper-skip-identification"),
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
