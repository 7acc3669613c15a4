<?xml version="1.0"?>
<robot name="dae_mesh">
  <link name="base_link">
    <collision>
      <geometry>
        <mesh filename="meshes/base.dae"/>
      </geometry>
    </collision>
  </link>
</robot>
