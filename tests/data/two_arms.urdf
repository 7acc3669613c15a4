<?xml version="1.0"?>
<!-- Two equally deep leaves and no tool0: the default tip is ambiguous. -->
<robot name="two_arms">
  <link name="base_link"/>
  <joint name="left_1" type="revolute">
    <parent link="base_link"/><child link="left_link"/>
    <origin xyz="0 0.2 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="left_link"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
  <joint name="right_1" type="prismatic">
    <parent link="base_link"/><child link="right_link"/>
    <origin xyz="0 -0.2 0.1" rpy="0.1 0.2 0.3"/><axis xyz="1 1 0"/>
    <limit lower="-0.5" upper="0.5" effort="1" velocity="0.2"/>
  </joint>
  <link name="right_link">
    <collision><geometry><cylinder radius="0.05" length="0.2"/></geometry></collision>
    <collision><origin xyz="0 0 0.1"/><geometry><sphere radius="0.04"/></geometry></collision>
  </link>
</robot>
