"""Designed identification motions of a user's arm, cached on disk by what determines them.

Designing an optimal exciting motion (:func:`~adaptive_interaction.reference.
optimal_exciting_trajectory`) takes one to three minutes; the result depends only on the
arm's model, the posture, the surface, the motion's length, harmonics and base frequency,
the limits and the seed. :func:`designed_motion` hashes those (SHA-256 of their values
rounded to 1e-10, so that a last-digit difference of an IK solution does not miss) and
keeps the motion as JSON in :func:`cache_folder`: a second run on the same arm starts at
once, with the same motion to the bit (the trajectory's own fields are stored, and JSON's
floats read back exactly). A changed URDF, posture or limit is another key: a new design.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..reference import ExcitationLimits, ExcitingTrajectory, optimal_exciting_trajectory
from ..robot import Robot

#: The environment variable that moves the cache (default ``$XDG_CACHE_HOME`` or
#: ``~/.cache``, then ``adaptive-interaction/motions``).
CACHE_VARIABLE = "ADAPTIVE_INTERACTION_CACHE"
#: Bumped when the optimiser changes what it returns for the same inputs.
DESIGN_VERSION = 1


def cache_folder() -> Path:
    """Where designed motions are kept (``$ADAPTIVE_INTERACTION_CACHE`` if set)."""
    override = os.environ.get(CACHE_VARIABLE)
    if override:
        return Path(override).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "adaptive-interaction" / "motions"


def motion_key(
    robot: Robot,
    posture: ArrayLike,
    duration: float,
    *,
    harmonics: int,
    base_frequency: float,
    limits: ExcitationLimits,
    surface: tuple[ArrayLike, ArrayLike] | None,
    seed: int,
) -> str:
    """The hexadecimal key of a design: the model (joints, placements, inertias, limits,
    friction, rotor inertia, gravity, the tip frame's placement) and every input."""
    model = robot.model
    digest = hashlib.sha256(f"v{DESIGN_VERSION} {robot.tip_frame}".encode())
    for joint, placement, inertia in zip(
        model.joints[1:], model.jointPlacements[1:], model.inertias[1:], strict=True
    ):
        digest.update(joint.shortname().encode())
        _update(digest, placement.homogeneous, inertia.toDynamicParameters())
    _update(
        digest,
        model.lowerPositionLimit,
        model.upperPositionLimit,
        model.velocityLimit,
        model.effortLimit,
        model.damping,
        model.friction,
        model.armature,
        model.gravity.linear,
        model.frames[robot.tip_frame_id].placement.homogeneous,
        np.asarray(posture, dtype=float),
        [duration, harmonics, base_frequency, seed],
        list(dataclasses.asdict(limits).values()),
        [] if surface is None else np.concatenate([np.ravel(s) for s in surface]),
    )
    return digest.hexdigest()[:24]


def _update(digest: Any, *arrays: ArrayLike) -> None:
    for array in arrays:
        values = np.round(np.asarray(array, dtype=float), 10) + 0.0  # -0.0 hashes as 0.0
        digest.update(np.where(np.isfinite(values), values, 0.0).tobytes())
        digest.update(np.isfinite(values).tobytes())


def designed_motion(
    robot: Robot,
    posture: ArrayLike,
    duration: float,
    *,
    harmonics: int,
    base_frequency: float,
    limits: ExcitationLimits | None = None,
    surface: tuple[ArrayLike, ArrayLike] | None = None,
    seed: int = 0,
    cache: bool = True,
    progress: Callable[[int, int], None] | None = None,
) -> tuple[ExcitingTrajectory, bool]:
    """The optimal exciting motion for these inputs, and whether it came from the cache.

    Args:
        robot, posture, duration, harmonics, base_frequency, limits, surface, seed: As
            :func:`~adaptive_interaction.reference.optimal_exciting_trajectory`.
        cache: Read and write :func:`cache_folder` (``False``: always design, keep nothing).
        progress: Passed to the optimiser on a miss (``progress(done, total)``).
    """
    limits = ExcitationLimits() if limits is None else limits
    key = motion_key(
        robot,
        posture,
        duration,
        harmonics=harmonics,
        base_frequency=base_frequency,
        limits=limits,
        surface=surface,
        seed=seed,
    )
    path = cache_folder() / f"{key}.json"
    model = None if robot.nq == robot.nv else robot.model
    if cache and path.is_file():
        try:
            return _read(path, model), True
        except (OSError, ValueError, KeyError, TypeError):
            pass  # unreadable (cut short, or another version's): designed again below
    motion, _ = optimal_exciting_trajectory(
        robot,
        posture,
        duration,
        harmonics=harmonics,
        base_frequency=base_frequency,
        limits=limits,
        surface=surface,
        seed=seed,
        progress=progress,
    )
    if cache:
        _write(path, motion, robot.name)
    return motion, False


def _read(path: Path, model: object) -> ExcitingTrajectory:
    record = json.loads(path.read_text())
    return ExcitingTrajectory(
        np.asarray(record["posture"], dtype=float),
        np.asarray(record["amplitudes"], dtype=float),
        np.asarray(record["frequencies"], dtype=float),
        np.asarray(record["phases"], dtype=float),
        float(record["duration"]),
        model,
    )


def _write(path: Path, motion: ExcitingTrajectory, robot_name: str) -> None:
    """Write atomically (a temporary file renamed), so a reader never sees half a file; a
    cache that cannot be written is warned of and skipped (the motion is still returned)."""
    record = {
        "robot": robot_name,
        "posture": motion.posture.tolist(),
        "amplitudes": motion.amplitudes.tolist(),
        "frequencies": motion.frequencies.tolist(),
        "phases": motion.phases.tolist(),
        "duration": motion.duration,
    }
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        partial = path.with_suffix(f".{os.getpid()}.tmp")
        partial.write_text(json.dumps(record) + "\n")
        partial.replace(path)
    except OSError as error:
        warnings.warn(
            f"motion cache: cannot write {path} ({error.strerror}); the next run designs "
            f"the motion again (set {CACHE_VARIABLE} to a writable folder)",
            UserWarning,
            stacklevel=3,
        )
