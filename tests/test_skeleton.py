"""The stick figure drawn for an arm whose URDF has no visual geometry (without it such an
arm would replay with no robot at all)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import adaptive_interaction as ai
from adaptive_interaction.analysis import viz
from adaptive_interaction.analysis.skeleton import skeleton_geometry

from .small_arms import LIGHT_3R


@pytest.fixture(scope="module")
def light_arm(tmp_path_factory) -> ai.Robot:
    path = tmp_path_factory.mktemp("arm") / "light3.urdf"
    path.write_text(LIGHT_3R)
    return ai.load_robot(path, load_visuals=True)


def test_each_capsule_spans_two_joint_origins_in_any_pose(light_arm):
    """At a random pose, every capsule's axis runs from its joint's origin to the next
    joint's (or the tip's) origin: its centre is their midpoint and its half length half
    their distance, to rounding (1e-12 m on an arm of about 1 m)."""
    robot = light_arm
    assert robot.visual_model.ngeoms == 0  # the URDF has no <visual>
    geometry = skeleton_geometry(robot)
    model, data = robot.model, robot.model.createData()
    q = np.random.default_rng(3).uniform(-1.5, 1.5, robot.nq)
    pin.framesForwardKinematics(model, data, q)
    placements = pin.GeometryData(geometry)
    pin.updateGeometryPlacements(model, data, geometry, placements, q)
    origins = [data.oMi[j].translation for j in range(model.njoints)]
    segments = [(model.parents[j], origins[j]) for j in range(1, model.njoints)]
    segments.append(
        (model.frames[robot.tip_frame_id].parentJoint, data.oMf[robot.tip_frame_id].translation)
    )
    # A segment of zero length (joint 1 at the world origin here) is drawn by its sphere.
    ends = [end for joint, end in segments if np.linalg.norm(end - origins[joint]) > 1e-9]
    capsules = [(i, g) for i, g in enumerate(geometry.geometryObjects) if "link" in g.name]
    spheres = [g for g in geometry.geometryObjects if "joint" in g.name]
    assert len(spheres) == model.njoints - 1
    assert len(capsules) == len(ends) == model.njoints - 1  # the world post has no length
    for (index, capsule), end in zip(capsules, ends, strict=True):
        start = data.oMi[capsule.parentJoint].translation
        placed = placements.oMg[index]
        np.testing.assert_allclose(placed.translation, (start + end) / 2, atol=1e-12)
        half = capsule.geometry.halfLength
        assert half == pytest.approx(np.linalg.norm(end - start) / 2, abs=1e-12)
        tip_of_axis = placed.translation + half * placed.rotation[:, 2]
        np.testing.assert_allclose(tip_of_axis, end, atol=1e-12)


class _RecordingViewer:
    """A stand-in for ``meshcat.Visualizer`` that records the objects set in the scene."""

    def __init__(self, objects: list[tuple[str, str]] | None = None, path: str = "") -> None:
        self.objects = [] if objects is None else objects
        self.path = path

    def __getitem__(self, name: str) -> _RecordingViewer:
        return _RecordingViewer(self.objects, f"{self.path}/{name}")

    def set_object(self, geometry: object, material: object = None) -> None:
        self.objects.append((self.path, type(geometry).__name__))

    def __getattr__(self, name: str):  # set_transform, set_property, delete, ...
        return lambda *args, **kwargs: None


def test_the_view_of_an_arm_without_visuals_draws_its_skeleton(light_arm):
    """The SceneView of an arm without meshes puts the skeleton's spheres and capsules in
    the scene, one object per geometry, and draws a pose."""
    viewer = _RecordingViewer()
    view = viz.SceneView(light_arm, viewer=viewer)
    assert view.robot.visual_model.ngeoms == skeleton_geometry(light_arm).ngeoms == 6
    assert view.update(np.zeros(light_arm.nq), force=True)
    drawn = [path for path, _ in viewer.objects if path.startswith("/robot/visuals/skeleton_")]
    assert sum("skeleton_joint_" in path for path in drawn) == 3
    assert sum("skeleton_link_" in path for path in drawn) == 3


def test_a_users_urdf_named_like_a_bundled_robot_draws_itself(tmp_path):
    """The viewer draws a user's URDF from its own file, not from the registry's robot of
    the same name: a user's ``ur5.urdf`` (a 3R without visuals) gets its own skeleton,
    not the registry's UR5 (which would be refused: "has other joints")."""
    path = tmp_path / "ur5.urdf"
    path.write_text(LIGHT_3R)
    robot = ai.load_robot(path)
    assert robot.name == "ur5"
    view = viz.SceneView(robot, viewer=_RecordingViewer())
    assert view.robot.visual_model.ngeoms == skeleton_geometry(robot).ngeoms
