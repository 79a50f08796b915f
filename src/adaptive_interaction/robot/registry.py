"""Named robots: the bundled paper arm and the example-robot-data arms, and where their
files are."""

from __future__ import annotations

import sys
from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path

from ..errors import InvalidArgument, RobotNotFound


@dataclass(frozen=True)
class RobotSpec:
    """Where a named robot comes from and how to load it.

    Attributes:
        urdf: Path of the URDF, relative to its data root.
        tip_frame: Default tip (contact) frame.
        srdf: Path of the SRDF (rotor parameters, reference posture), if any.
        locked_joints: Joints fixed at their reference-posture value (grippers).
        wrench: Default estimated wrench components.
        bundled: True for robots shipped inside this package.
    """

    urdf: str
    tip_frame: str
    srdf: str | None = None
    locked_joints: tuple[str, ...] = ()
    wrench: tuple[str, ...] = ("fx", "fy", "fz")
    bundled: bool = False


ROBOTS: dict[str, RobotSpec] = {
    "paper_2dof": RobotSpec(
        "paper_2dof.urdf", "tip", srdf="paper_2dof.srdf", wrench=("fx", "fz"), bundled=True
    ),
    "panda": RobotSpec(
        "panda_description/urdf/panda.urdf",
        "panda_hand_tcp",
        srdf="panda_description/srdf/panda.srdf",
        locked_joints=("panda_finger_joint1", "panda_finger_joint2"),
    ),
    "ur3": RobotSpec("ur_description/urdf/ur3_robot.urdf", "tool0"),
    "ur5": RobotSpec("ur_description/urdf/ur5_robot.urdf", "tool0", "ur_description/srdf/ur5.srdf"),
    "ur10": RobotSpec("ur_description/urdf/ur10_robot.urdf", "tool0"),
    "kinova": RobotSpec(
        "kinova_description/robots/kinova.urdf",
        "j2s6s200_end_effector",
        srdf="kinova_description/srdf/kinova.srdf",
    ),
    "xarm7": RobotSpec(
        "xarm_description/urdf/xarm7.urdf", "link_eef", srdf="xarm_description/srdf/xarm7.srdf"
    ),
    "z1": RobotSpec(
        "z1_description/urdf/z1.urdf",
        "gripperStator",
        srdf="z1_description/srdf/z1.srdf",
        locked_joints=("jointGripper",),
    ),
}


def robot_names() -> tuple[str, ...]:
    """Names accepted by :func:`load_robot` (besides URDF paths)."""
    return tuple(ROBOTS)


@cache
def example_robot_data_root() -> Path | None:
    """The ``share`` folder holding example-robot-data's robots, or ``None`` if absent.

    example-robot-data >= 6 installs its files under ``<site-packages>/cmeel.prefix/share``;
    mesh URIs ``package://example-robot-data/...`` resolve against that folder.
    """
    for entry in sys.path:
        share = Path(entry or ".") / "cmeel.prefix" / "share"
        if (share / "example-robot-data" / "robots").is_dir():
            return share
    return None


def _bundled_dir() -> Path:
    return Path(str(resources.files("adaptive_interaction") / "robots"))


def resolve(
    name_or_path: str | Path, srdf: str | Path | None
) -> tuple[RobotSpec | None, Path, list[str], Path | None, str]:
    if not isinstance(name_or_path, (str, Path)):
        raise InvalidArgument("name_or_path", "a robot name or a URDF path", repr(name_or_path))
    key = str(name_or_path)
    spec = ROBOTS.get(key)
    if spec is not None:
        if spec.bundled:
            root = _bundled_dir()
        else:
            share = example_robot_data_root()
            if share is None:
                raise RobotNotFound(key, robot_names())
            root = share / "example-robot-data" / "robots"
        urdf = root / spec.urdf
        default_srdf = root / spec.srdf if spec.srdf else None
        package_dirs = [str(root.parent.parent)] if not spec.bundled else [str(root)]
        srdf_path = Path(srdf) if srdf is not None else default_srdf
        return spec, urdf, package_dirs, srdf_path, key
    path = Path(name_or_path)
    if not path.is_file():
        raise RobotNotFound(key, robot_names())
    share = example_robot_data_root()
    package_dirs = [str(path.parent)] + ([str(share)] if share else [])
    srdf_path = Path(srdf) if srdf is not None else path.with_suffix(".srdf")
    return None, path.resolve(), package_dirs, srdf_path, path.stem
