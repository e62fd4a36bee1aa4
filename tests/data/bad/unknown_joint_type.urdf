<?xml version="1.0"?>
<!-- Broken on purpose: joint "j_bad" has type "weird". -->
<robot name="unknown_joint_type">
  <link name="base"/>
  <link name="body">
    <collision>
      <geometry>
        <box size="0.1 0.1 0.1"/>
      </geometry>
    </collision>
  </link>
  <joint name="j_bad" type="weird">
    <parent link="base"/>
    <child link="body"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
