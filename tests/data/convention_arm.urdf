<?xml version="1.0"?>
<!-- A synthetic chain that exercises URDF conventions: rpy on every origin, unnormalised and
     negative axes, a fixed joint mid-chain, prismatic and continuous joints, a world link above
     the base. No meshes; boxes only. -->
<robot name="convention_arm">
  <link name="world"/>
  <joint name="world_fixed" type="fixed">
    <parent link="world"/><child link="base"/>
    <origin xyz="0.3 -0.2 0.1" rpy="0.1 -0.2 0.7"/>
  </joint>
  <link name="base"><collision><geometry><box size="0.3 0.3 0.1"/></geometry></collision></link>
  <joint name="a1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.25" rpy="0 0 0.3"/><axis xyz="0 0 -1"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
  </joint>
  <link name="l1"/>
  <joint name="a2" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.1 0.05 0.2" rpy="1.5707963267948966 0.2 -0.4"/><axis xyz="0 2 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="2"/>
  </joint>
  <link name="l2"/>
  <joint name="mid_fixed" type="fixed">
    <parent link="l2"/><child link="l2b"/>
    <origin xyz="0.4 0 0.02" rpy="-0.3 0.5 0.1"/>
  </joint>
  <link name="l2b"><collision><origin xyz="0.1 0 0" rpy="0 0.3 0"/><geometry><box size="0.2 0.05 0.05"/></geometry></collision></link>
  <joint name="a3" type="prismatic">
    <parent link="l2b"/><child link="l3"/>
    <origin xyz="0.05 0.01 -0.03" rpy="0.2 0.1 3.0"/><axis xyz="1 1 1"/>
    <limit lower="-0.1" upper="0.3" effort="10" velocity="0.5"/>
  </joint>
  <link name="l3"/>
  <joint name="a4" type="continuous">
    <parent link="l3"/><child link="l4"/>
    <origin xyz="0.3 -0.02 0.01" rpy="0 -1.2 0"/><axis xyz="0.3 -0.4 0.5"/>
  </joint>
  <link name="l4"/>
  <joint name="a5" type="revolute">
    <parent link="l4"/><child link="l5"/>
    <origin xyz="0.0 0.07 0.12" rpy="2.9 0.4 -2.2"/><axis xyz="-1 0 0"/>
    <limit lower="-2.5" upper="2.5" effort="10" velocity="3"/>
  </joint>
  <link name="l5"/>
  <joint name="a6" type="revolute">
    <parent link="l5"/><child link="l6"/>
    <origin xyz="0.09 0.0 0.0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6" upper="6" effort="10" velocity="3"/>
  </joint>
  <link name="l6"/>
  <joint name="tip_fixed" type="fixed">
    <parent link="l6"/><child link="tool0"/>
    <origin xyz="0.01 0.02 0.15" rpy="0.5 0.6 0.7"/>
  </joint>
  <link name="tool0"/>
</robot>
