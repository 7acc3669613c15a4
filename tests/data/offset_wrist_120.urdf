<?xml version="1.0"?>
<!-- A test arm (kinematics only, written for the tests): a collaborative arm in the UR layout with 120 mm wrist offsets (d4 = d5 = 120 mm, d6 = 100 mm), no closed form. -->
<robot name="offset_wrist_120">
  <link name="base_link"/>
  <link name="shoulder_link"/>
  <link name="upper_arm_link"/>
  <link name="forearm_link"/>
  <link name="wrist_1_link"/>
  <link name="wrist_2_link"/>
  <link name="wrist_3_link"/>
  <link name="tool0"/>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin rpy="0 0 0" xyz="0 0 0.16"/>
    <axis xyz="0 0 1"/>
    <limit effort="100" lower="-6.283185307179586" upper="6.283185307179586" velocity="3.14"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin rpy="1.5707963267948966 0 0" xyz="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="100" lower="-6.283185307179586" upper="6.283185307179586" velocity="3.14"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin rpy="0 0 0" xyz="-0.5 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="100" lower="-3.141592653589793" upper="3.141592653589793" velocity="3.14"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin rpy="0 0 0" xyz="-0.45 0 0.12"/>
    <axis xyz="0 0 1"/>
    <limit effort="100" lower="-6.283185307179586" upper="6.283185307179586" velocity="3.14"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin rpy="1.5707963267948966 0 0" xyz="0 -0.12 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="100" lower="-6.283185307179586" upper="6.283185307179586" velocity="3.14"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin rpy="1.5707963267948966 3.141592653589793 3.141592653589793" xyz="0 0.1 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="100" lower="-6.283185307179586" upper="6.283185307179586" velocity="3.14"/>
  </joint>
  <joint name="wrist_3-tool0" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
  </joint>
</robot>
