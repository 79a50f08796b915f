<?xml version="1.0"?>
<!--
  The 2-DOF arm of "Adaptive interaction robot control with estimation of contact force",
  Table 2. It moves in the vertical x-z plane under gravity (-z); both joints rotate about -y,
  so q = 0 points the arm along +x and a positive angle lifts it towards +z:
      tip = (L1 cos q1 + L2 cos(q1+q2), 0, L1 sin q1 + L2 sin(q1+q2)).

  Values from the paper (Table 2; "Kgf" is read as kg, the inertia coefficients as kg m^2
  about the centre of mass, axis normal to the plane, as in Sciavicco-Siciliano's two-link model):
    M1 = 9.78 kg, I1 = 0.334 kg m^2, L1 = 0.359 m, Lc1 = 0.136 m
    M2 = 4.45 kg, I2 = 0.063 kg m^2, L2 = 0.24 m
    Mm2 = 14 kg (motor 2, at the elbow, carried by link 1)
    Ir1 = 0.267 kg m^2 (rotor inertia of motor 1: armature of joint 1, in paper_2dof.srdf)

  Values the paper leaves out, chosen here:
    Lc2 = L2 / 2 = 0.12 m         link 2 taken as a uniform link.
    Ir2 = Ir1 = 0.267 kg m^2      the same motor at both joints (the paper gives one motor's
                                  data); armature of joint 2, in paper_2dof.srdf.
    Is  = 0.0252 kg m^2           motor-2 stator as a solid cylinder, 14 kg, radius 0.06 m
                                  (1/2 m r^2), about the elbow axis.
    Mp = 0, Ip = 0                no payload in the bundled arm; the paper-adaptive scenario adds
                                  one to the simulated plant only.
    F = diag(0.5, 0.5) N m s/rad  viscous friction (the paper's F is not given): the order of a
                                  geared DC motor's viscous coefficient; small against K_D = 10.
    out-of-plane inertias         Ixx of each link (about its length) set to 1 % of the in-plane
                                  value; they never act in planar motion (their regressor columns
                                  are zero) but keep each body physically valid.
    joint limits +-pi, 200 N m, 10 rad/s: wide enough never to act in the paper's task.
-->
<robot name="paper_2dof">
  <link name="base_link"/>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="200" velocity="10"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0.136 0 0" rpy="0 0 0"/>
      <mass value="9.78"/>
      <inertia ixx="0.00334" ixy="0" ixz="0" iyy="0.334" iyz="0" izz="0.334"/>
    </inertial>
    <visual>
      <origin xyz="0.1795 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.025" length="0.359"/></geometry>
    </visual>
  </link>

  <!-- Motor 2 (stator, 14 kg) sits at the elbow and moves with link 1. -->
  <joint name="motor2_mount" type="fixed">
    <parent link="link1"/>
    <child link="motor2"/>
    <origin xyz="0.359 0 0" rpy="0 0 0"/>
  </joint>

  <link name="motor2">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="14.0"/>
      <inertia ixx="0.0252" ixy="0" ixz="0" iyy="0.0252" iyz="0" izz="0.0252"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.06" length="0.08"/></geometry>
    </visual>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.359 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="200" velocity="10"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0.12 0 0" rpy="0 0 0"/>
      <mass value="4.45"/>
      <inertia ixx="0.00063" ixy="0" ixz="0" iyy="0.063" iyz="0" izz="0.063"/>
    </inertial>
    <visual>
      <origin xyz="0.12 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.02" length="0.24"/></geometry>
    </visual>
  </link>

  <!-- The tool tip: the contact point of the paper, at the end of link 2. -->
  <joint name="tip_joint" type="fixed">
    <parent link="link2"/>
    <child link="tip"/>
    <origin xyz="0.24 0 0" rpy="0 0 0"/>
  </joint>

  <link name="tip">
    <visual>
      <geometry><sphere radius="0.015"/></geometry>
    </visual>
  </link>
</robot>
