"""How well a run followed a surface it was not told: force, normal estimate, path.

Everything is measured against the *true* surface's local geometry (its
:meth:`~adaptive_interaction.simulation.Surface.normal_at`), not the nominal normal that
the plane-based :func:`~.metrics.contact_metrics` uses.

Definitions, per control step (``x`` the tip, ``p(t)`` the nominal path):

* the *intended point* ``c(t) = p − d(p) n(p)``: the path's nearest-point projection on
  the true undeformed surface (``d`` the surface's signed depth, ``n`` its normal into it);
* the *tangential path error* ``‖(I − n_c n_cᵀ)(x − c)‖`` with ``n_c = n(c)``: how far the
  tip is from the intended point along the surface (the distance into the surface is the
  force loop's business, ``h_d / k``);
* the *normal force* ``n(x)·h`` (the true wrench along the true normal at the tip);
* the *normal angle error* ``∠(n̂, n(x))`` between ``log.n_hat`` and the true normal.
"""

from __future__ import annotations

import math

import numpy as np

from .._validation import FloatArray
from ..simulation import Log, Scenario, Surface


def intended_points(surface: Surface, path: FloatArray) -> FloatArray:
    """``c = p − d(p) n(p)`` of path points (N, 3) [m] on the undeformed surface."""
    return np.array([p - surface.penetration(p) * surface.normal_at(p) for p in path])


def tangential_path_error(surface: Surface, tip: FloatArray, path: FloatArray) -> FloatArray:
    """``‖(I − n_c n_cᵀ)(x − c)‖`` per step (N,) [m] (module docstring)."""
    intended = intended_points(surface, path)
    normals = np.array([surface.normal_at(c) for c in intended])
    offset = tip - intended
    along = np.einsum("ij,ij->i", offset, normals)
    return np.linalg.norm(offset - along[:, None] * normals, axis=1)


def normal_angle_error(surface: Surface, tip: FloatArray, n_hat: FloatArray) -> FloatArray:
    """``∠(n̂, n(x))`` per step (N,) [rad]."""
    normals = np.array([surface.normal_at(x) for x in tip])
    cross = np.linalg.norm(np.cross(n_hat, normals), axis=1)
    return np.arctan2(cross, np.einsum("ij,ij->i", n_hat, normals))


def surface_metrics(log: Log, scenario: Scenario) -> dict[str, float]:
    """Over the final window (the last ``window`` seconds), against the true surface.

    Keys: ``final_surface_force_error``: max ``|n(x)·h − h_d| / h_d``;
    ``final_normal_angle_error``: max ``∠(n̂, n(x))`` [rad] (and ``_deg``);
    ``final_tangential_path_error``: max tangential path error [m]; ``task_normal_angle_error``
    and ``task_tangential_path_error_surface``: the same maxima over the task once in contact
    (the first step with ``n(x)·h > 0``; NaN if the tip never touched, then also the final
    force error is 1: no force).
    """
    surface, desired = scenario.task.contact, scenario.task.desired_force
    scale = desired if desired > 0 else 1.0
    final = log.t >= log.t[-1] - scenario.task.window + 0.5 * scenario.dt
    path = np.array([scenario.task.path.sample(t - scenario.free_duration)[0] for t in log.t])
    normals = np.array([surface.normal_at(x) for x in log.x])
    force = np.einsum("ij,ij->i", log.h[:, :3], normals)
    angle = normal_angle_error(surface, log.x, log.n_hat)
    tangential = tangential_path_error(surface, log.x, path)
    touched = np.flatnonzero((log.t >= scenario.free_duration) & (force > 0.0))
    after = np.zeros(len(log.t), dtype=bool)
    if touched.size:
        after[touched[0] :] = True
    nan = float("nan")
    return {
        "final_surface_force_error": float(np.max(np.abs(force[final] - desired)) / scale),
        "final_normal_angle_error": float(np.max(angle[final])),
        "final_normal_angle_error_deg": math.degrees(float(np.max(angle[final]))),
        "final_tangential_path_error": float(np.max(tangential[final])),
        "task_normal_angle_error": float(np.max(angle[after])) if touched.size else nan,
        "task_tangential_path_error_surface": float(np.max(tangential[after]))
        if touched.size
        else nan,
    }
