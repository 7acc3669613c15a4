<?xml version="1.0"?>
<robot name="missing_mesh">
  <link name="base_link"/>
  <joint name="j1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="link_1">
    <collision>
      <geometry>
        <mesh filename="meshes/does_not_exist.stl"/>
      </geometry>
    </collision>
  </link>
</robot>
