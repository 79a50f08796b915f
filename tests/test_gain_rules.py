"""Each rule of ``Gains.for_robot``, on an arm where it binds: a dropped or loosened rule fails.

The caps keep an ordinary arm from diverging, so each is checked where it decides the gain:

* the damping cap ``dt λ_max(B⁻¹ K_D) <= MAX_DAMPING_STEP`` with the joints' coupling: a
  Panda with joints 5 and 7 locked and its shoulder raised to −0.4 rad (joints 1 and 3
  nearly align: coupling over 5) at 200 Hz, where 20 /s times the coupling is over 0.5 a
  period;
* the force build rate ``Λ / (k K_h) >= FORCE_BUILD_RATE`` on a surface much stiffer than
  the arm's position loop (the Panda on 5000 N/m), and the damping raised with it to keep
  the faster ``σ``–``h̃`` loop damped, within the same cap;
* ``joint_coupling`` against its closed form.

The bounds are written as numbers (0.5 a period, 2 /s), not read from the module's
constants, so that a loosened constant fails too.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import adaptive_interaction as ai
from adaptive_interaction.control import gains as rules
from adaptive_interaction.dynamics.wrench import wrench_indices


@pytest.fixture(scope="module")
def coupled_panda() -> ai.Robot:
    return ai.load_robot("panda", locked_joints=("panda_joint5", "panda_joint7"))


def test_joint_coupling_is_its_closed_form() -> None:
    """``D^½ B⁻¹ D^½`` of ``[[1, r], [r, 1]]`` has eigenvalues ``1 / (1 ± r)``."""
    for r in (0.0, 0.5, 0.9):
        B = np.array([[1.0, r], [r, 1.0]])
        assert rules.joint_coupling(B) == pytest.approx(1.0 / (1.0 - r), rel=1e-12)
    assert rules.joint_coupling(np.diag([0.1, 4.0, 30.0])) == pytest.approx(1.0, rel=1e-12)


def test_the_damping_cap_binds_on_a_coupled_arm_at_a_low_rate(coupled_panda) -> None:
    robot = coupled_panda
    q = robot.reference_posture.copy()
    q[1] = -0.4
    coupling = rules.joint_coupling(rules.mass_matrix(robot, q))
    rate = 200.0
    assert rules.DAMPING_RATE * coupling / rate > rules.MAX_DAMPING_STEP  # the cap binds
    gains = ai.Gains.for_robot(robot, q, control_rate=rate)
    step = rules.damping_rate(robot, q, np.asarray(gains.k_d)) / rate
    assert step == pytest.approx(0.5, rel=1e-9)  # MAX_DAMPING_STEP
    # At 1 kHz the cap does not bind: the damping rate is the rule's 20 /s.
    free = ai.Gains.for_robot(robot, q, control_rate=1000.0)
    np.testing.assert_allclose(
        free.k_d, rules.DAMPING_RATE * np.diag(rules.mass_matrix(robot, q)), rtol=1e-12
    )


def test_the_force_builds_at_its_rate_on_a_stiff_surface() -> None:
    robot = ai.load_robot("panda")
    q = robot.reference_posture
    stiffness = 5000.0
    plain = ai.Gains.for_robot(robot)
    pressed = ai.Gains.for_robot(robot, contact_stiffness=stiffness)
    forces = np.array([name in ("fx", "fy", "fz") for name in robot.wrench])
    k_h = np.broadcast_to(np.asarray(pressed.k_h, dtype=float), forces.shape)
    build = rules.SLOPE / (stiffness * k_h[forces])
    assert np.all(build >= 2.0 * (1.0 - 1e-12))  # FORCE_BUILD_RATE: 2 /s
    assert np.min(build) == pytest.approx(2.0, rel=1e-9)  # it binds
    assert np.all(k_h[forces] < float(np.max(plain.k_h)))  # tighter than the plain rule
    # The σ–h̃ loop, faster than the plain rule's, stays damped (ζ = 0.7) and within the damping cap.
    B = rules.mass_matrix(robot, q)
    model = robot.model
    jacobian = pin.computeFrameJacobian(
        model, model.createData(), q, robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED
    )
    SJ = jacobian[list(wrench_indices(robot.wrench))]
    mobility = np.diag(SJ @ np.linalg.solve(B, SJ.T))
    omega = float(np.sqrt(np.max(mobility / k_h)))
    rate = float(np.max(np.asarray(pressed.k_d) / np.diag(B)))
    assert rate >= 2.0 * rules.ESTIMATE_DAMPING_RATIO * omega * (1.0 - 1e-9) or (
        rate * rules.joint_coupling(B) / 1000.0 == pytest.approx(rules.MAX_DAMPING_STEP, rel=1e-9)
    )
    assert rules.damping_rate(robot, q, np.asarray(pressed.k_d)) / 1000.0 <= 0.5 * (1.0 + 1e-12)


@pytest.mark.parametrize(
    ("force", "stiffness", "expected_gap"),
    [(5.0, 5000.0, 0.003), (5.0, 1e6, 1.5e-5), (0.8, 1000.0, 0.0024)],
    ids=["gap-capped", "stiff-surface", "paper-like"],
)
def test_the_task_sizes_follow_their_rules(force, stiffness, expected_gap) -> None:
    """The start's gap is 3 mm or three set-point penetrations if less; the press goes
    the gap plus three penetrations past the start; the shift bound is 2 cm or twice the
    gap and a penetration if more. Numbers from the rules' docstrings."""
    from adaptive_interaction.scenarios import task_sizing

    depth = force / stiffness
    assert task_sizing.gap(force, stiffness) == pytest.approx(expected_gap, rel=1e-12)
    assert task_sizing.press_depth(force, stiffness) == pytest.approx(
        expected_gap + 3.0 * depth, rel=1e-12
    )
    assert task_sizing.max_shift(force, stiffness) == pytest.approx(
        max(0.02, 2.0 * (expected_gap + depth)), rel=1e-12
    )
    # A soft surface: the shift bound grows past 2 cm (100 N/m at 5 N needs 5 cm).
    assert task_sizing.max_shift(5.0, 100.0) == pytest.approx(2.0 * (0.003 + 0.05))


def test_the_heavy_damping_warning_names_a_slider_s_units(tmp_path) -> None:
    """K_D on a prismatic joint is a force per velocity (N s/m), not a torque's N m s/rad:
    the warning that K_D is too heavy for the period says so, naming the slider's index."""
    from .small_arms import RP_SHORT_SLIDER

    path = tmp_path / "rp.urdf"
    path.write_text(RP_SHORT_SLIDER)
    robot = ai.load_robot(path, tip_frame="tcp")
    ctrl = ai.AdaptiveInteractionController(ai.Regressor(robot), gains=ai.Gains(k_d=1e4))
    q, zero = np.array([0.3, 0.1]), np.zeros(2)
    with pytest.warns(
        ai.errors.DivergingDamping, match=r"N m s/rad \(N s/m on the prismatic joint \[1\]\)"
    ):
        ctrl.step(q, zero, q, zero, zero, 1e-3)
