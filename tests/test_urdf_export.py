"""``write_urdf`` → ``load_robot``: identified parameters survive the round trip on every arm."""

from __future__ import annotations

import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import adaptive_interaction as ai
from adaptive_interaction.dynamics import NonPhysicalParameters

from .arms import ARMS, source
from .conftest import ROBOT_NAMES
from .small_arms import planar_3r


def _regressor(robot: ai.Robot) -> ai.Regressor:
    # Every block on, so friction and armature are exported even where the URDF has none.
    return ai.Regressor(robot, viscous_friction=True, armature=True, coulomb_friction=True)


def _identified(regressor: ai.Regressor, seed: int) -> np.ndarray:
    """A physical π unlike the URDF's: each body moved, rotated and rescaled, friction set."""
    rng = np.random.default_rng(seed)
    pi = regressor.true_parameters().copy()
    model = regressor.model
    for j in range(1, model.njoints):
        inertia = model.inertias[j]
        rotation = pin.exp3(rng.normal(size=3))
        scaled = pin.Inertia(
            inertia.mass * rng.uniform(0.5, 2.0) + 0.1,
            inertia.lever + rng.uniform(-0.02, 0.02, 3),
            rotation @ (inertia.inertia + 1e-3 * np.eye(3)) @ rotation.T,
        )
        pi[10 * (j - 1) : 10 * j] = scaled.toDynamicParameters()
    n = regressor.n_params - regressor.n_inertial
    pi[regressor.n_inertial :] = rng.uniform(0.01, 1.0, n)
    return pi


def _round_trip(robot: ai.Robot, pi: np.ndarray, path: Path) -> tuple[ai.Robot, np.ndarray]:
    written = ai.dynamics.write_urdf(robot, pi, path, regressor=_regressor(robot))
    loaded = ai.load_robot(written, tip_frame=robot.tip_frame)
    return loaded, _regressor(loaded).true_parameters()


def _assert_same(pi: np.ndarray, back: np.ndarray) -> None:
    # Floats are written with 17 digits; m c and the inertia about the joint origin are
    # rebuilt from (m, c, I_c) in a few flops: rounding is ~1e-15 of the largest entry,
    # the bound is 1e-9 relative.
    np.testing.assert_allclose(back, pi, rtol=1e-9, atol=1e-9 * np.max(np.abs(pi)))


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_round_trip_on_every_named_robot(name: str, tmp_path: Path) -> None:
    robot = ai.load_robot(name)
    pi = _identified(_regressor(robot), seed=1)
    loaded, back = _round_trip(robot, pi, tmp_path / "identified.urdf")
    assert loaded.nv == robot.nv and loaded.joint_names == robot.joint_names
    _assert_same(pi, back)
    # The kinematics is untouched (locked joints became fixed at their locked value).
    q = pin.randomConfiguration(robot.model)
    np.testing.assert_allclose(_tip(loaded, q), _tip(robot, q), atol=1e-12)  # rounding only


def _tip(robot: ai.Robot, q: np.ndarray) -> np.ndarray:
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    return np.asarray(data.oMf[robot.tip_frame_id].homogeneous)


@pytest.mark.parametrize("name", sorted(ARMS))
def test_round_trip_on_every_user_arm(name: str, tmp_path: Path) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ai.errors.MimicJointsLocked)
        robot = ai.load_robot(source(name), ARMS[name][1], lock_off_chain=True)
    pi = _identified(_regressor(robot), seed=2)
    _, back = _round_trip(robot, pi, tmp_path / f"{name}.urdf")
    _assert_same(pi, back)


def test_urdf_values_round_trip_with_the_default_regressor(tmp_path: Path) -> None:
    robot = ai.load_robot("paper_2dof")
    regressor = ai.Regressor(robot)
    path = ai.dynamics.write_urdf(robot, regressor.true_parameters(), tmp_path / "same.urdf")
    assert path.with_suffix(".srdf").is_file()  # the rotor inertia lives there
    back = ai.Regressor(ai.load_robot(path)).true_parameters()
    np.testing.assert_allclose(back, regressor.true_parameters(), rtol=1e-12, atol=0.0)


def test_non_physical_parameters_are_refused_naming_the_body(tmp_path: Path) -> None:
    robot = ai.load_robot("panda")
    regressor = ai.Regressor(robot)
    pi = regressor.true_parameters().copy()
    pi[10 * 3] = -1.0  # the fourth body's mass
    with pytest.raises(NonPhysicalParameters, match="panda_link4: mass -1 kg"):
        ai.dynamics.write_urdf(robot, pi, tmp_path / "bad.urdf")
    assert not (tmp_path / "bad.urdf").exists()
    pi = regressor.true_parameters().copy()
    pi[regressor.n_inertial] = -0.5  # a negative viscous friction
    with pytest.raises(NonPhysicalParameters, match=r"panda_joint1\.fv"):
        ai.dynamics.write_urdf(robot, pi, tmp_path / "bad.urdf")


def test_wrong_inputs_are_refused(tmp_path: Path) -> None:
    robot = ai.load_robot("paper_2dof")
    with pytest.raises(ai.errors.InvalidArgument, match="parameters"):
        ai.dynamics.write_urdf(robot, np.zeros(3), tmp_path / "x.urdf")
    with pytest.raises(ai.errors.InvalidArgument, match="regressor"):
        ai.dynamics.write_urdf(
            robot, np.zeros(3), tmp_path / "x.urdf", regressor=ai.Regressor(robot, base=True)
        )
    with pytest.raises(ai.errors.InvalidArgument, match="robot"):
        ai.dynamics.write_urdf("paper_2dof", np.zeros(3), tmp_path / "x.urdf")  # type: ignore[arg-type]


def test_a_massless_link_round_trips_without_an_inertial(tmp_path: Path) -> None:
    """an arm with a link without ``<inertial>`` could not be exported (its ten
    zeros are not a rigid body). All-zero bodies are written as they load, without one;
    a body that is zero in mass only is still refused, by name."""
    (tmp_path / "arm.urdf").write_text(planar_3r(middle_mass=None))
    robot = ai.load_robot(tmp_path / "arm.urdf")
    pi = ai.Regressor(robot).true_parameters()
    assert not np.any(pi[10:20])  # the middle body (no <inertial>)
    pi[0] *= 1.5  # a heavier first link
    written = ai.dynamics.write_urdf(robot, pi, tmp_path / "out.urdf")
    # To rounding: the URDF holds c = (m c) / m, which loads back as m c.
    loaded = ai.Regressor(ai.load_robot(written)).true_parameters()
    np.testing.assert_allclose(loaded, pi, rtol=1e-15, atol=0)
    links = {link.get("name"): link for link in ET.parse(written).getroot().iter("link")}
    assert links["l2"].find("inertial") is None and links["l3"].find("inertial") is not None
    pi[14] = 1e-4  # an inertia on a body of zero mass
    with pytest.raises(NonPhysicalParameters, match="l2"):
        ai.dynamics.write_urdf(robot, pi, tmp_path / "bad.urdf")
