<?xml version="1.0"?>
<!--
  HEAVY VARIANT, generated from nachi7601.urdf: every link mass, every inertia component and
  every joint effort limit multiplied by 6 (1,017 kg of links instead of 170 kg, the order of a
  200 kg-payload arm); kinematics, limits of position and velocity, and collision geometry
  unchanged. For the physics twin's tracking on a heavy arm (scenarios/heavy.yaml).

  A Nachi-7601-like six-axis arm (MZ25 class), written for PROPS twin after the robot of
  Kang, Kim and Lee, "Development and Verification of a Robot Off-line Programming System for Die
  Polishing Process". Not the manufacturer's data: an industrial geometry of that class with link
  shifts at the wrist, so that no three consecutive joint axes meet in a point and the inverse
  kinematics has no closed form.

  Geometry at q = 0 (base frame, metres): J1 vertical through the origin; J2 (y) at x 0.170,
  z 0.550; J3 (y) 0.880 above J2; J4 (x) 0.190 above J3 (elbow offset); J5 (y) 0.810 along x
  from J3 and shifted 0.035 in z from J4 (wrist shift); J6 (x) 0.115 beyond J5, shifted 0.020 in z
  from J5 and 0.025 in y (wrist shifts). tool0 (z out of the flange) sits on the J6 axis.
  Collision geometry: boxes and pyramids (frustum meshes in ../meshes), as the paper's models.
-->
<robot name="nachi7601_heavy">
  <link name="base_link">
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.60 0.60 0.10"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><mesh filename="package://nachi7601/meshes/base_pyramid.stl"/></geometry>
    </collision>
  </link>

  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.30" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="18000" velocity="2.8798"/>
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0.05 0 0.12" rpy="0 0 0"/>
      <mass value="480"/>
      <inertia ixx="9.6" ixy="0" ixz="0" iyy="10.8" iyz="0" izz="11.4"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://nachi7601/meshes/shoulder_pyramid.stl"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.13 0 0.20" rpy="0 0 0"/>
      <geometry><box size="0.30 0.34 0.16"/></geometry>
    </collision>
  </link>

  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.170 0 0.250" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.3963" upper="2.3562" effort="18000" velocity="2.8798"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0 0 0.44" rpy="0 0 0"/>
      <mass value="240"/>
      <inertia ixx="20.4" ixy="0" ixz="0" iyy="20.4" iyz="0" izz="1.2"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.01 0.44" rpy="0 0 0"/>
      <geometry><box size="0.18 0.16 1.08"/></geometry>
    </collision>
  </link>

  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 0.880" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6180" upper="2.6180" effort="9000" velocity="3.0543"/>
  </joint>
  <link name="link_3">
    <inertial>
      <origin xyz="0.10 0 0.12" rpy="0 0 0"/>
      <mass value="210"/>
      <inertia ixx="3" ixy="0" ixz="0" iyy="5.4" iyz="0" izz="4.8"/>
    </inertial>
    <collision>
      <origin xyz="0.02 0.02 0.08" rpy="0 0 0"/>
      <geometry><box size="0.26 0.20 0.34"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.26 0 0.19" rpy="0 0 0"/>
      <geometry><box size="0.28 0.15 0.15"/></geometry>
    </collision>
  </link>

  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0.400 0 0.190" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.3161" upper="3.3161" effort="2400" velocity="5.9341"/>
  </joint>
  <link name="link_4">
    <inertial>
      <origin xyz="0.18 0 0" rpy="0 0 0"/>
      <mass value="60"/>
      <inertia ixx="0.18" ixy="0" ixz="0" iyy="0.72" iyz="0" izz="0.72"/>
    </inertial>
    <collision>
      <origin xyz="0.11 0 0" rpy="0 0 0"/>
      <geometry><box size="0.22 0.13 0.13"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.22 0 0.010" rpy="0 0 0"/>
      <geometry><mesh filename="package://nachi7601/meshes/wrist_pyramid.stl"/></geometry>
    </collision>
  </link>

  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0.410 0 0.035" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.3562" upper="2.3562" effort="1800" velocity="5.9341"/>
  </joint>
  <link name="link_5">
    <inertial>
      <origin xyz="0.05 0.01 0.01" rpy="0 0 0"/>
      <mass value="24"/>
      <inertia ixx="0.036" ixy="0" ixz="0" iyy="0.048" iyz="0" izz="0.048"/>
    </inertial>
    <collision>
      <origin xyz="0.045 0.012 0.010" rpy="0 0 0"/>
      <geometry><box size="0.13 0.10 0.10"/></geometry>
    </collision>
  </link>

  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0.115 0.025 0.020" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-6.2832" upper="6.2832" effort="900" velocity="8.9012"/>
  </joint>
  <link name="link_6">
    <inertial>
      <origin xyz="-0.008 0 0" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.0024" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.0012"/>
    </inertial>
    <collision>
      <origin xyz="-0.008 0 0" rpy="0 0 0"/>
      <geometry><box size="0.016 0.09 0.09"/></geometry>
    </collision>
  </link>

  <joint name="joint_6-tool0" type="fixed">
    <parent link="link_6"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
  <link name="tool0"/>
</robot>
