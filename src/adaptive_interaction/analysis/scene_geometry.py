"""Where the replay draws things, as rigid transforms (4, 4): a force arrow, the surface's
slab, the camera's view of the task, and the scale that hides a node."""

from __future__ import annotations

import numpy as np

from .._validation import FloatArray
from ..simulation import Scenario

#: meshcat animates scales, not visibility: a node shown at this scale is hidden.
HIDDEN_SCALE = [1e-9, 1e-9, 1e-9]
#: The transform of a hidden node.
HIDDEN = np.diag([*HIDDEN_SCALE, 1.0])


def arrow_pose(tip: FloatArray, vector: FloatArray) -> tuple[FloatArray, list[float]]:
    """Rigid transform and scale taking meshcat's unit cylinder (along y, centred) to an
    arrow along ``vector`` that ends at ``tip`` (a force drawn pushing on its point)."""
    length = float(np.linalg.norm(vector))
    if length < 1e-9:
        return np.eye(4), HIDDEN_SCALE
    y = vector / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(y[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    x = np.cross(y, helper)
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2] = x, y, np.cross(x, y)
    T[:3, 3] = tip - 0.5 * vector
    return T, [1.0, length, 1.0]


def arrow_transform(tip: FloatArray, vector: FloatArray) -> FloatArray:
    """:func:`arrow_pose` as one homogeneous matrix (scale folded in)."""
    T, scale = arrow_pose(tip, vector)
    return T @ np.diag([*scale, 1.0])


def translation(point: FloatArray) -> FloatArray:
    T = np.eye(4)
    T[:3, 3] = point
    return T


def slab_pose(scenario: Scenario) -> FloatArray:
    """The surface slab's pose (4, 4): its top face on the surface, under the path's middle."""
    n, point = scenario.task.contact.normal, scenario.task.contact.point
    middle = 0.5 * (scenario.task.path.start + scenario.task.path.end)
    center = middle + (point - middle) @ n * n
    z = -n
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2] = x, np.cross(z, x), z
    T[:3, 3] = center + 0.01 * n  # the slab's top face is the surface
    return T


def camera_view(
    nv: int, scenario: Scenario | None, tip: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """The camera's target and its offset from it [m] (world axes): halfway to the base
    from the path's middle (or the tip at rest), at the task's height, seen across the
    arm's plane; a spatial arm's across the path, from beyond the tool."""
    target = tip if scenario is None else 0.5 * (scenario.task.path.start + scenario.task.path.end)
    target = np.array([0.5 * target[0], 0.5 * target[1], target[2]])
    offset = np.array([0.35, -1.0, 0.3])  # the planar arm, seen across its x-z plane
    if nv >= 6 and scenario is not None:
        # The arrows (3 and 6 cm along the path) then stand side by side.
        along = scenario.task.path.end - scenario.task.path.start
        along[2] = 0.0
        along = along / max(float(np.linalg.norm(along)), 1e-9)
        across = np.cross([0.0, 0.0, 1.0], along)
        if across @ target < 0:
            across = -across
        target = 0.5 * (scenario.task.path.start + scenario.task.path.end)
        target[2] += 0.15
        offset = 0.9 * across - 0.25 * along + np.array([0.0, 0.0, 0.35])
    return target, offset
