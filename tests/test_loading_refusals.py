"""``load_robot``'s refusals of a wrench, SRDF or lock it cannot use, and the lock forms."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import adaptive_interaction as ai

from .small_arms import LIGHT_3R


def test_load_robot_refusals_name_the_argument(tmp_path):
    """The wrench, SRDF and lock arguments of ``load_robot``: each refusal names its
    argument and what came."""
    cases = [
        ({"wrench": "fx"}, ai.InvalidArgument, "wrench: expected a tuple of component names"),
        ({"wrench": ("fx", "fw")}, ai.InvalidArgument, "wrench: expected component names"),
        ({"locked_joints": [1]}, ai.InvalidArgument, "locked_joints: expected joint names"),
        ({"locked_joints": 5}, ai.InvalidArgument, "locked_joints: expected a sequence of joint"),
        ({"locked_joints": ["nope"]}, ai.InvalidArgument, "locked_joints: expected joints of"),
        (
            {"locked_joints": ["universe"]},  # the model's root is not a joint to lock
            ai.InvalidArgument,
            "locked_joints: expected joints of the model ['joint1', 'joint2'], got ['universe']",
        ),
        ({"srdf": tmp_path / "none.srdf"}, ai.ModelError, "srdf: no such file"),
        ({"tip_frame": 3}, ai.InvalidArgument, "tip_frame: expected a str, got int"),
    ]
    for kwargs, error, start in cases:
        with pytest.raises(error) as info:
            ai.load_robot("paper_2dof", **kwargs)
        assert str(info.value).startswith(start), str(info.value)
    unreadable = tmp_path / "bad.srdf"
    unreadable.write_text("<robot><group_state name='home' group='arm'><joint name=")
    with pytest.raises(ai.ModelError, match="^srdf: cannot read"):
        ai.load_robot("paper_2dof", srdf=unreadable)


def test_rotor_parameters_of_an_unknown_joint_are_named(tmp_path):
    """Pinocchio's loadRotorParameters skips a joint it does not find, so a typo in the
    SRDF left that joint's armature at 0 without a word: a warning names it (a
    warning, since a larger robot's SRDF, TALOS's for its arm, names joints the arm lacks)."""
    srdf = tmp_path / "typo.srdf"
    srdf.write_text(
        '<robot name="paper_2dof"><rotor_params>'
        '<joint name="joint1" mass="0.267" gear_ratio="1.0"/>'
        '<joint name="jointX" mass="0.267" gear_ratio="1.0"/>'
        "</rotor_params></robot>"
    )
    with pytest.warns(
        ai.errors.SrdfJointsSkipped, match=r"^srdf: <rotor_params> of typo.srdf .*'jointX'"
    ):
        robot = ai.load_robot("paper_2dof", srdf=srdf)
    np.testing.assert_array_equal(robot.model.armature, [0.267, 0.0])  # joint2's is skipped
    np.testing.assert_array_equal(ai.load_robot("paper_2dof").model.armature, [0.267, 0.267])


def test_an_srdf_pinocchio_reads_but_xml_does_not_still_loads(tmp_path):
    """The joint-name check parses the SRDF as XML; where that fails (an undeclared
    ``xacro:`` prefix) it steps aside and Pinocchio reads the file as before."""
    srdf = tmp_path / "xacro.srdf"
    srdf.write_text(
        '<robot name="paper_2dof"><xacro:property name="m" value="1"/><rotor_params>'
        '<joint name="joint1" mass="0.267" gear_ratio="1.0"/>'
        '<joint name="joint2" mass="0.267" gear_ratio="1.0"/>'
        "</rotor_params></robot>"
    )
    robot = ai.load_robot("paper_2dof", srdf=srdf)
    np.testing.assert_array_equal(robot.model.armature, [0.267, 0.267])


def test_a_lock_given_as_cos_sin_is_its_angle():
    """``(cos, sin)`` (how ``Robot.locked_joints`` reports a continuous joint) locks at the
    angle ``atan2(sin, cos)``: the same robot as the angle itself."""
    angle = 0.4
    by_pair = ai.load_robot("panda", locked_joints={"panda_joint7": (np.cos(angle), np.sin(angle))})
    by_angle = ai.load_robot("panda", locked_joints={"panda_joint7": angle})
    assert by_pair.nv == by_angle.nv == 6
    np.testing.assert_allclose(
        by_pair.locked_joints["panda_joint7"], by_angle.locked_joints["panda_joint7"], rtol=1e-15
    )
    np.testing.assert_allclose(by_pair.locked_joints["panda_joint7"], [angle], rtol=1e-15)


def test_swapped_joint_limits_are_refused_by_name(tmp_path):
    """``lower > upper`` (swapped in the URDF) is no range at all: the sampling of random
    configurations failed on it deep inside NumPy; loading refuses it, naming the joint."""
    urdf = tmp_path / "swapped.urdf"
    urdf.write_text(LIGHT_3R.replace('lower="-2.5" upper="2.5"', 'lower="1.5" upper="-1.5"', 1))
    with pytest.raises(ai.ModelError) as info:
        ai.load_robot(urdf)
    assert str(info.value) == (
        "urdf: joint 'j2' of swapped.urdf has limits lower=1.5 > upper=-1.5: expected "
        "lower <= upper (swapped?)"
    )


def test_an_inertia_no_rigid_body_has_is_named_at_load(tmp_path):
    """``ixx > iyy + izz`` breaks the triangle inequality of principal moments: Pinocchio
    simulates it, the physical identification refuses it much later (after designing a
    motion); loading warns at once, naming the link. A point mass lumped with fixed links
    (±1e-20 kg m² of rounding, iCub's legs) is not warned about."""
    bad = tmp_path / "bad_inertia.urdf"
    bad.write_text(LIGHT_3R.replace('ixx="1e-4" iyy="7e-4"', 'ixx="2e-3" iyy="7e-4"', 1))
    with pytest.warns(ai.errors.NonPhysicalInertia, match=r"^urdf: link 'l2' of bad_inertia"):
        ai.load_robot(bad)
    point = tmp_path / "point_mass.urdf"
    point.write_text(
        LIGHT_3R.replace('ixx="1e-4" iyy="7e-4" izz="7e-4"', 'ixx="-1e-20" iyy="0" izz="0"', 1)
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error", ai.errors.NonPhysicalInertia)
        ai.load_robot(point)
