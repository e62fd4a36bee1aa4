<?xml version="1.0"?>
<!-- Broken on purpose: joint "j_nan" has origin xyz "0 nan 0". -->
<robot name="nan_origin">
  <link name="base"/>
  <link name="body">
    <collision>
      <geometry>
        <box size="0.1 0.1 0.1"/>
      </geometry>
    </collision>
  </link>
  <joint name="j_nan" type="revolute">
    <parent link="base"/>
    <child link="body"/>
    <origin xyz="0 nan 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
