"""Small arms written as URDF text for the tests: the kinds of arm users bring (light,
redundant planar, a short slider, a pan-tilt, a massless link, a Cartesian pair of sliders)."""

from __future__ import annotations

#: A light spatial 3R (0.3, 0.2, 0.1 kg links).
LIGHT_3R = """<?xml version="1.0"?>
<robot name="light3">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0 0 0.1"/><mass value="0.3"/>
    <inertia ixx="1e-3" iyy="1e-3" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.1 0 0"/><mass value="0.2"/>
    <inertia ixx="1e-4" iyy="7e-4" izz="7e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l3"><inertial><origin xyz="0.075 0 0"/><mass value="0.1"/>
    <inertia ixx="5e-5" iyy="2e-4" izz="2e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="5" velocity="5"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="5" velocity="5"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.2 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="5" velocity="5"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="l3"/><child link="tool"/>
    <origin xyz="0.15 0 0"/></joint>
</robot>
"""


def planar_3r(middle_mass: float | None = 0.05) -> str:
    """A planar 3R in the xz plane (0.3, middle, 0.2 kg links: a light arm); the middle
    link without an ``<inertial>`` when ``middle_mass`` is ``None``."""
    middle = (
        ""
        if middle_mass is None
        else f'<inertial><origin xyz="0.02 0 0"/><mass value="{middle_mass}"/>'
        '<inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>'
    )
    return f"""<?xml version="1.0"?>
<robot name="planar3r">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.1 0 0"/><mass value="0.3"/>
    <inertia ixx="1e-4" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l2">{middle}</link>
  <link name="l3"><inertial><origin xyz="0.1 0 0"/><mass value="0.2"/>
    <inertia ixx="1e-4" iyy="7e-4" izz="7e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tool0"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="5"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.2 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="10" velocity="5"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.05 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="10" velocity="5"/></joint>
  <joint name="tool" type="fixed"><parent link="l3"/><child link="tool0"/>
    <origin xyz="0.2 0 0"/></joint>
</robot>
"""


#: Two sliders, x then z: a 2 kg carriage carrying a 0.5 kg ram.
CARTESIAN_XZ = """<?xml version="1.0"?>
<robot name="cartesian_xz">
  <link name="base"/>
  <link name="carriage"><inertial><mass value="2.0"/>
    <inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="ram"><inertial><mass value="0.5"/>
    <inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="x" type="prismatic"><parent link="base"/><child link="carriage"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="100" velocity="1"/></joint>
  <joint name="z" type="prismatic"><parent link="carriage"/><child link="ram"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="100" velocity="1"/></joint>
</robot>
"""


#: A revolute joint and a slider of 0.2 m travel.
RP_SHORT_SLIDER = """<?xml version="1.0"?>
<robot name="rp_short">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.1 0 0"/><mass value="1.0"/>
    <inertia ixx="1e-3" iyy="5e-3" izz="5e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="slider"><inertial><origin xyz="0.05 0 0"/><mass value="0.5"/>
    <inertia ixx="1e-4" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tcp"/>
  <joint name="rot" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 -1 0"/><limit lower="-3" upper="3" effort="20" velocity="5"/></joint>
  <joint name="slide" type="prismatic"><parent link="l1"/><child link="slider"/>
    <origin xyz="0.2 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.0" upper="0.2" effort="20" velocity="1"/></joint>
  <joint name="tcp_joint" type="fixed"><parent link="slider"/><child link="tcp"/>
    <origin xyz="0.1 0 0"/></joint>
</robot>
"""


#: A pan-tilt: two joints, the tip on a sphere.
PAN_TILT = """<?xml version="1.0"?>
<robot name="pantilt">
  <link name="base"/>
  <link name="pan"><inertial><mass value="0.5"/>
    <inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tilt"><inertial><origin xyz="0.15 0 0"/><mass value="0.3"/>
    <inertia ixx="1e-4" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="pan"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="5" velocity="5"/></joint>
  <joint name="j2" type="revolute"><parent link="pan"/><child link="tilt"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="5" velocity="5"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="tilt"/><child link="tool"/>
    <origin xyz="0.3 0 0"/></joint>
</robot>
"""


#: A planar RPR in the xz plane: a shoulder, a 0.25 m slide along the upper arm, a wrist.
PLANAR_RPR = """<?xml version="1.0"?>
<robot name="planar_rpr">
  <link name="base"/>
  <link name="upper"><inertial><origin xyz="0.15 0 0"/><mass value="1.0"/>
    <inertia ixx="1e-3" iyy="8e-3" izz="8e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="slider"><inertial><origin xyz="0.05 0 0"/><mass value="0.5"/>
    <inertia ixx="1e-4" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="hand"><inertial><origin xyz="0.07 0 0"/><mass value="0.3"/>
    <inertia ixx="1e-4" iyy="6e-4" izz="6e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tool"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <axis xyz="0 -1 0"/><limit lower="-3" upper="3" effort="40" velocity="3"/></joint>
  <joint name="slide" type="prismatic"><parent link="upper"/><child link="slider"/>
    <origin xyz="0.3 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.0" upper="0.25" effort="40" velocity="0.5"/></joint>
  <joint name="wrist" type="revolute"><parent link="slider"/><child link="hand"/>
    <origin xyz="0.1 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-2.5" upper="2.5" effort="10" velocity="3"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="hand"/><child link="tool"/>
    <origin xyz="0.15 0 0"/></joint>
</robot>
"""


#: A SCARA: two revolute joints about z, a 0.2 m quill down, a wrist about z, and a tool
#: tilted 20° about x, 6 cm off the flange (the unknown-tool case: a tool the task's
#: normal does not line up with).
SCARA_TILTED_TOOL = """<?xml version="1.0"?>
<robot name="scara_tilted">
  <link name="base"/>
  <link name="arm1"><inertial><origin xyz="0.15 0 0"/><mass value="2.0"/>
    <inertia ixx="2e-3" iyy="1.5e-2" izz="1.5e-2" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="arm2"><inertial><origin xyz="0.12 0 0"/><mass value="1.2"/>
    <inertia ixx="1e-3" iyy="6e-3" izz="6e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="quill"><inertial><origin xyz="0 0 -0.1"/><mass value="0.4"/>
    <inertia ixx="1.5e-3" iyy="1.5e-3" izz="5e-5" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="flange"><inertial><origin xyz="0.01 0 -0.02"/><mass value="0.2"/>
    <inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm1"/>
    <origin xyz="0 0 0.4"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="60" velocity="3"/></joint>
  <joint name="j2" type="revolute"><parent link="arm1"/><child link="arm2"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="30" velocity="3"/></joint>
  <joint name="quill" type="prismatic"><parent link="arm2"/><child link="quill"/>
    <origin xyz="0.25 0 0"/><axis xyz="0 0 -1"/>
    <limit lower="0.0" upper="0.2" effort="100" velocity="0.5"/></joint>
  <joint name="j4" type="revolute"><parent link="quill"/><child link="flange"/>
    <origin xyz="0 0 -0.2"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="5" velocity="5"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="flange"/><child link="tool"/>
    <origin xyz="0.02 0 -0.06" rpy="0.349 0 0"/></joint>
</robot>
"""
