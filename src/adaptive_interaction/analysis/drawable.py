"""What the replay draws of a robot: its URDF visuals, or a stick figure.

A robot loaded without visuals is reloaded with them (through the registry's package
folders for a named robot); a URDF without visual geometry, or whose meshes cannot be
found, is drawn as a stick figure (:func:`~.skeleton.skeleton_geometry`), the latter
with a :class:`~adaptive_interaction.errors.StickFigureDrawn` warning.
"""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

from ..errors import AdaptiveInteractionError, MeshesMissing, StickFigureDrawn
from ..robot import Robot, load_robot, robot_names
from ..robot.registry import resolve
from .skeleton import skeleton_geometry


def drawable(robot: Robot) -> Robot:
    """The robot with its visual geometry loaded (meshes resolved); a stick figure
    (:func:`~.skeleton.skeleton_geometry`) for a URDF without visuals, or with a warning
    (:class:`~adaptive_interaction.errors.StickFigureDrawn`) for one whose meshes cannot be
    loaded. Call it before a long run to check what the replay will draw."""
    if robot.visual_model is not None:
        return _or_skeleton(robot)
    source = _urdf_source(robot)
    if source is None:
        raise AdaptiveInteractionError(f"viz: robot {robot.name!r} has no URDF to draw")
    try:
        loaded = load_robot(source, tip_frame=robot.tip_frame, load_visuals=True)
    except MeshesMissing as missing:
        warnings.warn(f"viz: drawing a stick figure: {missing}", StickFigureDrawn, stacklevel=3)
        return _or_skeleton(robot)
    if loaded.nq != robot.nq:
        raise AdaptiveInteractionError(f"viz: the URDF of {robot.name!r} has other joints")
    return _or_skeleton(dataclasses.replace(robot, visual_model=loaded.visual_model))


def _urdf_source(robot: Robot) -> str | Path | None:
    """What to load the visuals from: the registered name when the robot is that named
    robot (its meshes resolve through the registry's package folders; ``"ur5+payload"``
    draws as ur5), else its own URDF (a user's ``ur5.urdf`` is not the registry's)."""
    base_name = robot.name.split("+")[0]
    if base_name in robot_names() and (
        robot.urdf_path is None
        or Path(robot.urdf_path).resolve() == resolve(base_name, None)[1].resolve()
    ):
        return base_name
    return robot.urdf_path


def _or_skeleton(robot: Robot) -> Robot:
    """``robot``, or with its stick figure as visuals when it has no visual geometry."""
    if robot.visual_model is not None and robot.visual_model.ngeoms > 0:
        return robot
    return dataclasses.replace(robot, visual_model=skeleton_geometry(robot))
