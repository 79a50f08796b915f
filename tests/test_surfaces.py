"""Surfaces beyond the horizontal plane: any plane, a sphere, a cylinder.

Tolerances: the geometric quantities are closed-form (round-off, 1e-12); the two plants
agree on the wrench to MuJoCo's impedance floor (1 %, as in ``test_mujoco.py``) and the
direction of MuJoCo's contact normal to 1e-3 rad (its sphere–sphere and sphere–capsule
colliders are analytic; what is left is the soft constraint's residual velocity term).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

import adaptive_interaction as ai
from adaptive_interaction.errors import InvalidArgument
from adaptive_interaction.simulation import Surface
from adaptive_interaction.simulation.build import build_tracker, task_start_configuration
from adaptive_interaction.simulation.curved_surfaces import ContactCylinder, ContactSphere

TILT = 0.2  # [rad]


def _tilted_plane(point: np.ndarray) -> ai.simulation.ContactPlane:
    return ai.simulation.ContactPlane((np.sin(TILT), 0.0, -np.cos(TILT)), point, 5000.0)


def test_sphere_geometry() -> None:
    sphere = ContactSphere((0.0, 0.0, 0.0), 0.3, 5000.0)
    np.testing.assert_allclose(sphere.point, [0.0, 0.0, 0.3])
    np.testing.assert_allclose(sphere.normal, [0.0, 0.0, -1.0])
    x = np.array([0.1, 0.2, 0.15])
    rho = np.linalg.norm(x)
    assert sphere.penetration(x) == pytest.approx(0.3 - rho, abs=1e-12)
    np.testing.assert_allclose(sphere.normal_at(x), -x / rho, atol=1e-12)
    np.testing.assert_allclose(sphere.wrench(x)[:3], 5000.0 * (0.3 - rho) * (-x / rho))
    np.testing.assert_array_equal(sphere.wrench(2 * x / rho), np.zeros(6))  # outside
    np.testing.assert_allclose(sphere.normal_at(np.zeros(3)), sphere.normal)  # the centre


def test_cylinder_geometry() -> None:
    cylinder = ContactCylinder((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), 0.2, 1000.0)
    np.testing.assert_allclose(cylinder.normal, [0.0, 0.0, -1.0])
    x = np.array([3.0, 0.05, 0.19])
    radial = np.array([0.0, 0.05, 0.19])
    depth = 0.2 - np.linalg.norm(radial)
    assert cylinder.penetration(x) == pytest.approx(depth, abs=1e-12)
    np.testing.assert_allclose(cylinder.normal_at(x), -radial / np.linalg.norm(radial))
    with pytest.raises(InvalidArgument, match="normal: expected a unit vector orthogonal"):
        ContactCylinder((0, 0, 0), (1, 0, 0), 0.2, 1000.0, normal=(1, 0, -1))
    with pytest.raises(InvalidArgument, match="normal: expected a normal for a vertical axis"):
        ContactCylinder((0, 0, 0), (0, 0, 1), 0.2, 1000.0)
    with pytest.raises(InvalidArgument, match="radius"):
        ContactCylinder((0, 0, 0), (0, 0, 1), -0.2, 1000.0, normal=(1, 0, 0))


@pytest.mark.parametrize(
    "surface",
    [
        _tilted_plane(np.zeros(3)),
        ContactSphere((0.0, 0.0, -0.3), 0.3, 5000.0, friction=0.4),
        ContactCylinder((0.0, 0.0, -0.3), (0.0, 1.0, 0.0), 0.3, 5000.0, friction=0.4),
    ],
)
def test_every_surface_is_a_surface(surface: Surface) -> None:
    """The protocol; friction drags along the tangential velocity, orthogonal to the local
    normal; ``translated`` and ``dataclasses.replace`` keep the kind."""
    assert isinstance(surface, Surface)
    x = np.array([0.02, 0.01, -0.001])
    velocity = np.array([0.1, 0.05, 0.02])
    h = surface.wrench(x, velocity=velocity)
    n = surface.normal_at(x)
    assert h[:3] @ n == pytest.approx(surface.stiffness * surface.penetration(x))
    tangential = h[:3] - (h[:3] @ n) * n
    v_t = velocity - (velocity @ n) * n
    assert np.linalg.norm(np.cross(tangential, v_t)) <= 1e-12 * np.linalg.norm(v_t)
    moved = surface.translated((0.0, 0.0, -0.01))
    assert type(moved) is type(surface)
    assert moved.penetration(x) == pytest.approx(surface.penetration(x) - 0.01 * -n[2], 1e-3)
    softer = dataclasses.replace(surface, stiffness=1.0)
    assert type(softer) is type(surface) and softer.stiffness == 1.0


def test_tilted_plane_normal_is_its_own() -> None:
    plane = _tilted_plane(np.zeros(3))
    np.testing.assert_allclose(np.linalg.norm(plane.normal), 1.0)
    np.testing.assert_array_equal(plane.normal_at(np.ones(3)), plane.normal)


def test_plant_refuses_what_is_no_surface(robots: dict[str, ai.Robot]) -> None:
    with pytest.raises(InvalidArgument, match="contact: expected a Surface or None"):
        ai.simulation.PinocchioPlant(robots["panda"], "table")  # type: ignore[arg-type]
    plant = ai.simulation.PinocchioPlant(robots["panda"], None)
    with pytest.raises(InvalidArgument, match="contact: expected a Surface or None"):
        plant.contact = "table"  # type: ignore[assignment]
    assert plant.contact is None  # the refused surface is not taken


# ------------------------------------------------------------------- both plants agree
def _push(plant: object, robot: ai.Robot, q0: np.ndarray, force: np.ndarray) -> None:
    """Gravity compensation, a joint damping (10 /s) and the Cartesian ``force`` [N], 4 s."""
    model, data = robot.model, robot.model.createData()
    plant.reset(q0)  # type: ignore[attr-defined]
    damping = 10.0 * np.diag(pin.crba(model, data, q0))
    for _ in range(4000):
        q, dq = plant.q, plant.dq  # type: ignore[attr-defined]
        g = pin.computeGeneralizedGravity(model, data, q)
        J = pin.computeFrameJacobian(model, data, q, robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED)
        plant.step(g + J[:3].T @ force - damping * dq, 1e-3)  # type: ignore[attr-defined]


def _surfaces(start: np.ndarray) -> dict[str, Surface]:
    return {
        "tilted plane": _tilted_plane(start + np.array([0.0, 0.0, -0.003])),
        "sphere": ContactSphere(start + np.array([0.05, 0.0, -0.303]), 0.3, 5000.0),
        "cylinder": ContactCylinder(start + np.array([0.0, 0.05, -0.303]), (1, 0, 0), 0.3, 5e3),
    }


@pytest.mark.parametrize("name", ["tilted plane", "sphere", "cylinder"])
def test_mujoco_renders_the_surface(name: str) -> None:
    """Pressed with 5 N along the start's normal (a frictionless curved surface lets the
    tip slide), MuJoCo's wrench is the library's law (6) at MuJoCo's tip, and the built-in
    plant's is the same law exactly."""
    pytest.importorskip("mujoco")
    from adaptive_interaction.simulation.mujoco import MujocoPlant

    scenario = ai.scenarios.get("panda-table")
    robot = scenario.robot
    q0 = task_start_configuration(scenario, build_tracker(scenario))
    surface = _surfaces(scenario.task.path.start)[name]
    force = 5.0 * surface.normal_at(scenario.task.path.start)
    for plant in (
        MujocoPlant(robot, surface, integrator="implicit-euler", substeps=4),
        ai.simulation.PinocchioPlant(robot, surface, integrator="implicit-euler", substeps=4),
    ):
        _push(plant, robot, q0, force)
        x, h = plant.tip_position(), plant.contact_wrench()
        assert surface.penetration(x) > 1e-4
        expected = surface.wrench(x)
        np.testing.assert_allclose(h[:3], expected[:3], atol=1e-2 * np.linalg.norm(expected))
        cosine = h[:3] @ expected[:3] / (np.linalg.norm(h[:3]) * np.linalg.norm(expected[:3]))
        assert np.arccos(min(cosine, 1.0)) < 1e-3


def test_mujoco_surface_kind_is_fixed() -> None:
    pytest.importorskip("mujoco")
    from adaptive_interaction.simulation.mujoco import MujocoPlant

    robot = ai.load_robot("panda")
    sphere = ContactSphere((0.5, 0.0, 0.0), 0.3, 5000.0)
    plant = MujocoPlant(robot, sphere)
    plant.contact = sphere.translated((0.0, 0.0, -0.1))  # a surface step: allowed
    with pytest.raises(InvalidArgument, match="a surface of the kind the plant was built with"):
        plant.contact = _tilted_plane(np.zeros(3))
    with pytest.raises(InvalidArgument, match="a radius larger than the tool's"):
        MujocoPlant(robot, ContactSphere((0.5, 0.0, 0.0), 0.004, 5000.0))
