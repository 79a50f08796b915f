"""The closed-form two-link IK: the same solution and derivatives as Newton, where it applies."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.reference import TwoLinkIK, two_link_ik
from adaptive_interaction.robot import example_robot_data_root
from adaptive_interaction.simulation.build import build_tracker

# Newton stops at a tip residual of 1e-13 m; with links of 0.1–0.36 m and a Jacobian whose
# condition number stays below ~10 on these paths, its angles are exact to ~1e-12 rad and
# J⁻¹ carries that to q̇, q̈: 1e-10 leaves a factor of 100 over the measured 1e-15.
AGREEMENT = 1e-10


def _double_pendulum() -> ai.Robot:
    root = example_robot_data_root()
    assert root is not None
    urdf = root / "example-robot-data/robots/double_pendulum_description/urdf/double_pendulum.urdf"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return ai.load_robot(urdf, tip_offset=(0.0, 0.0, 0.2))


def _circle(center: np.ndarray, axes: tuple[int, int], radius: float, t: float):
    """A circle in the task plane, with its velocity and acceleration at time ``t``."""
    a, b = axes
    x, v, acc = center.copy(), np.zeros(3), np.zeros(3)
    x[a] += radius * math.cos(2.0 * t)
    x[b] += radius * math.sin(3.0 * t)
    v[a], v[b] = -2.0 * radius * math.sin(2.0 * t), 3.0 * radius * math.cos(3.0 * t)
    acc[a], acc[b] = -4.0 * radius * math.cos(2.0 * t), -9.0 * radius * math.sin(3.0 * t)
    return x, v, acc


@pytest.mark.parametrize(
    ("which", "axes", "q0"),
    [
        ("paper", (0, 2), (0.4, 1.2)),
        ("paper", (0, 2), (-0.2, -1.8)),
        ("pendulum", (1, 2), (0.3, 0.9)),
    ],
)
def test_tracks_exactly_what_newton_tracks(paper_robot, which, axes, q0):
    """Along a Lissajous path (both elbow branches of the paper arm, and a second planar arm
    whose links start along z), the closed form and Newton agree on q, q̇ and q̈."""
    robot = paper_robot if which == "paper" else _double_pendulum()
    closed, newton = two_link_ik(robot, axes), ai.reference.InverseKinematics(robot, axes)
    assert isinstance(closed, TwoLinkIK)
    q0 = np.array(q0)
    closed.reset(q0)
    newton.reset(q0)
    center = closed.tip_position(q0)
    for k in range(300):
        t = 0.01 * k
        x, v, a = _circle(center, axes, 0.03, t)
        for mine, theirs in zip(
            closed.track(x, v, a, 0.01, t), newton.track(x, v, a, 0.01, t), strict=True
        ):
            np.testing.assert_allclose(mine, theirs, rtol=0, atol=AGREEMENT)
        np.testing.assert_allclose(
            closed.tip_position(closed._q)[list(axes)], x[list(axes)], atol=1e-13
        )


def test_keeps_the_elbow_branch_and_the_turn(paper_robot):
    """``solve`` stays on the guess's elbow branch, and within π of the guess on each joint
    (no 2π jump when a joint crosses ±π)."""
    ik = two_link_ik(paper_robot, (0, 2))
    assert ik is not None
    up, down = np.array([0.2, 1.0]), np.array([0.2, -1.0])
    target = ik.tip_position(up)
    mirrored = ik.solve(down, target)
    assert mirrored[1] < 0.0
    np.testing.assert_allclose(ik.tip_position(mirrored), target, atol=1e-13)
    np.testing.assert_allclose(ik.solve(up, target), up, atol=1e-13)
    across = np.array([math.pi - 0.01, 0.5])
    beyond = ik.tip_position(across + np.array([0.03, 0.0]))
    q = ik.solve(across, beyond)
    np.testing.assert_allclose(q, across + np.array([0.03, 0.0]), atol=1e-12)  # not −π + ...


def test_unreachable_and_singular_targets_raise(paper_robot):
    ik = two_link_ik(paper_robot, (0, 2))
    assert ik is not None
    with pytest.raises(
        ai.errors.UnreachableTarget, match=r"1.5000 s.*out of reach; task residual 1.4"
    ):
        ik.solve(np.array([0.2, 1.0]), np.array([2.0, 0.0, 0.0]), time=1.5)
    # Stretched to 1e-6 rad of the boundary: cos γ is still inside (−1, 1), J is singular.
    stretched = ik.tip_position(np.array([0.3, 1e-6]))
    ik.reset(np.array([0.3, 0.1]))
    with pytest.raises(ai.errors.UnreachableTarget, match="kinematic singularity"):
        ik.track(stretched, np.zeros(3), np.zeros(3), 1e-3)


def test_applies_only_where_the_closed_form_holds(paper_robot, robots):
    """Not on the wrong plane, not on a 6-joint arm, not on continuous joints (nq = 4)."""
    assert two_link_ik(paper_robot, (0, 1)) is None  # the joints turn about y, not z
    assert two_link_ik(robots["ur5"], (0, 1)) is None
    root = example_robot_data_root()
    assert root is not None
    urdf = root / "example-robot-data/robots/double_pendulum_description/urdf"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        continuous = ai.load_robot(urdf / "double_pendulum_continuous.urdf")
    assert two_link_ik(continuous, (1, 2)) is None


def test_the_paper_scenarios_use_it():
    for name in ("paper", "paper-adaptive"):
        assert isinstance(build_tracker(ai.scenarios.get(name)), TwoLinkIK)
