"""References: joint trajectories, Cartesian paths and the trackers that join them.

Parts:
    paths: :class:`LinearPath` (the contact path), rest-to-rest joint moves.
    exciting: :class:`ExcitingTrajectory` and :func:`exciting_trajectory` (eq. 12).
    optimal_exciting: :func:`optimal_exciting_trajectory`, Fourier coefficients minimising
        the condition number of the base information matrix under limits.
    excitation_limits: :class:`ExcitationLimits`, the bounds such a motion keeps, and
        :func:`limit_margins`, a motion's margins to them.
    tracker: the :class:`Tracker` protocol (``reset(q)``, ``track(x, v, a, dt, t)``).
    ik: :class:`InverseKinematics`, exact position IK (square tasks).
    two_link: :class:`TwoLinkIK`, the same in closed form for a planar two-link arm.
    clik: :class:`ClosedLoopIK`, closed-loop IK with a held tool orientation.
    tangent_plane: :class:`TangentPlanePath`, the path on the estimated tangent plane.
"""

from .clik import TOOL_DOWN, ClosedLoopIK
from .excitation_limits import ExcitationLimits, limit_margins
from .exciting import ExcitingTrajectory, exciting_trajectory
from .ik import InverseKinematics
from .optimal_exciting import (
    ExcitationQuality,
    excitation_quality,
    fourier_trajectory,
    optimal_exciting_trajectory,
)
from .paths import JointMove, JointTrajectory, LinearPath, RestToRestTour, TrajectorySequence
from .tangent_plane import TangentPlanePath
from .tracker import Tracker
from .two_link import TwoLinkIK, two_link_ik

__all__ = [
    "TOOL_DOWN",
    "ClosedLoopIK",
    "ExcitationLimits",
    "ExcitationQuality",
    "ExcitingTrajectory",
    "InverseKinematics",
    "JointMove",
    "JointTrajectory",
    "LinearPath",
    "RestToRestTour",
    "TangentPlanePath",
    "Tracker",
    "TrajectorySequence",
    "TwoLinkIK",
    "excitation_quality",
    "exciting_trajectory",
    "fourier_trajectory",
    "limit_margins",
    "optimal_exciting_trajectory",
    "two_link_ik",
]
