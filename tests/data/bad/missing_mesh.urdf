<?xml version="1.0"?>
<!-- Broken on purpose: link "body" names a mesh file that does not exist. -->
<robot name="missing_mesh">
  <link name="base"/>
  <link name="body">
    <collision>
      <geometry>
        <mesh filename="meshes/does_not_exist.stl"/>
      </geometry>
    </collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="body"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
