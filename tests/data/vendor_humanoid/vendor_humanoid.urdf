<?xml version="1.0"?>
<!-- vendor_humanoid: a third-party-style humanoid for issue 13, written by make_robot.py (do not edit).
     No link named Torso, a floating base, mesh-only collision, hands with only a visual, no
     acceleration limits, and a concave chest whose convex hull swallows the shoulder links. -->
<robot name="vendor_humanoid">
  <link name="world">
  </link>
  <link name="pelvis">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.0225333" ixy="0" ixz="0" iyy="0.0118667" iyz="0" izz="0.0277333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/pelvis.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/pelvis.stl"/></geometry>
    </collision>
  </link>
  <link name="chest">
    <inertial>
      <origin xyz="0 0 0.18" rpy="0 0 0"/>
      <mass value="8"/>
      <inertia ixx="0.109333" ixy="0" ixz="0" iyy="0.0901333" iyz="0" izz="0.0453333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/chest.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/chest.stl"/></geometry>
    </collision>
  </link>
  <link name="head">
    <inertial>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0036" ixy="0" ixz="0" iyy="0.0036" iyz="0" izz="0.0036"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/head.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/head.stl"/></geometry>
    </collision>
  </link>
  <link name="r_shoulder_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00024" ixy="0" ixz="0" iyy="0.00024" iyz="0" izz="0.00024"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/shoulder.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/shoulder.stl"/></geometry>
    </collision>
  </link>
  <link name="r_shoulder_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0001025" ixy="0" ixz="0" iyy="8e-05" iyz="0" izz="0.0001025"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/shoulder_roll.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/shoulder_roll.stl"/></geometry>
    </collision>
  </link>
  <link name="r_upper_arm_link">
    <inertial>
      <origin xyz="0 0 -0.09" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0036" ixy="0" ixz="0" iyy="0.0036" iyz="0" izz="0.00072"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/upper_arm.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/upper_arm.stl"/></geometry>
    </collision>
  </link>
  <link name="r_forearm_link">
    <inertial>
      <origin xyz="0 0 -0.085" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00209333" ixy="0" ixz="0" iyy="0.00209333" iyz="0" izz="0.000333333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/forearm.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/forearm.stl"/></geometry>
    </collision>
  </link>
  <link name="r_hand">
    <inertial>
      <origin xyz="0 0 -0.045" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.000323333" ixy="0" ixz="0" iyy="0.00039" iyz="0" izz="0.000173333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/hand.stl"/></geometry>
    </visual>
  </link>
  <link name="r_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.000216667" ixy="0" ixz="0" iyy="0.000216667" iyz="0" izz="0.0003"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/hip.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/hip.stl"/></geometry>
    </collision>
  </link>
  <link name="r_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="8e-05" ixy="0" ixz="0" iyy="8e-05" iyz="0" izz="8e-05"/>
    </inertial>
  </link>
  <link name="r_thigh_link">
    <inertial>
      <origin xyz="0 0 -0.16" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.0180208" ixy="0" ixz="0" iyy="0.0180208" iyz="0" izz="0.003375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/thigh.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/thigh.stl"/></geometry>
    </collision>
  </link>
  <link name="r_shin_link">
    <inertial>
      <origin xyz="0 0 -0.16" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.01272" ixy="0" ixz="0" iyy="0.01272" iyz="0" izz="0.00192"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/shin.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/shin.stl"/></geometry>
    </collision>
  </link>
  <link name="r_ankle_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="8e-05" ixy="0" ixz="0" iyy="8e-05" iyz="0" izz="8e-05"/>
    </inertial>
  </link>
  <link name="r_foot">
    <inertial>
      <origin xyz="0.02 0 -0.03" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00106667" ixy="0" ixz="0" iyy="0.00333333" iyz="0" izz="0.00418667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/foot.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/foot.stl"/></geometry>
    </collision>
  </link>
  <link name="l_shoulder_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00024" ixy="0" ixz="0" iyy="0.00024" iyz="0" izz="0.00024"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/shoulder.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/shoulder.stl"/></geometry>
    </collision>
  </link>
  <link name="l_shoulder_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0001025" ixy="0" ixz="0" iyy="8e-05" iyz="0" izz="0.0001025"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/shoulder_roll.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/shoulder_roll.stl"/></geometry>
    </collision>
  </link>
  <link name="l_upper_arm_link">
    <inertial>
      <origin xyz="0 0 -0.09" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0036" ixy="0" ixz="0" iyy="0.0036" iyz="0" izz="0.00072"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/upper_arm.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/upper_arm.stl"/></geometry>
    </collision>
  </link>
  <link name="l_forearm_link">
    <inertial>
      <origin xyz="0 0 -0.085" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00209333" ixy="0" ixz="0" iyy="0.00209333" iyz="0" izz="0.000333333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/forearm.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/forearm.stl"/></geometry>
    </collision>
  </link>
  <link name="l_hand">
    <inertial>
      <origin xyz="0 0 -0.045" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.000323333" ixy="0" ixz="0" iyy="0.00039" iyz="0" izz="0.000173333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/hand.stl"/></geometry>
    </visual>
  </link>
  <link name="l_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.000216667" ixy="0" ixz="0" iyy="0.000216667" iyz="0" izz="0.0003"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/hip.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/hip.stl"/></geometry>
    </collision>
  </link>
  <link name="l_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="8e-05" ixy="0" ixz="0" iyy="8e-05" iyz="0" izz="8e-05"/>
    </inertial>
  </link>
  <link name="l_thigh_link">
    <inertial>
      <origin xyz="0 0 -0.16" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.0180208" ixy="0" ixz="0" iyy="0.0180208" iyz="0" izz="0.003375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/thigh.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/thigh.stl"/></geometry>
    </collision>
  </link>
  <link name="l_shin_link">
    <inertial>
      <origin xyz="0 0 -0.16" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.01272" ixy="0" ixz="0" iyy="0.01272" iyz="0" izz="0.00192"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/shin.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/shin.stl"/></geometry>
    </collision>
  </link>
  <link name="l_ankle_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="8e-05" ixy="0" ixz="0" iyy="8e-05" iyz="0" izz="8e-05"/>
    </inertial>
  </link>
  <link name="l_foot">
    <inertial>
      <origin xyz="0.02 0 -0.03" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00106667" ixy="0" ixz="0" iyy="0.00333333" iyz="0" izz="0.00418667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/foot.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://vendor_humanoid/meshes/foot.stl"/></geometry>
    </collision>
  </link>
  <joint name="floating_base_joint" type="floating">
    <parent link="world"/>
    <child link="pelvis"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="waist_yaw_joint" type="revolute">
    <parent link="pelvis"/>
    <child link="chest"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="80" velocity="4"/>
  </joint>
  <joint name="head_yaw_joint" type="revolute">
    <parent link="chest"/>
    <child link="head"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.2" upper="1.2" effort="10" velocity="5"/>
  </joint>
  <joint name="r_shoulder_pitch_joint" type="revolute">
    <parent link="chest"/>
    <child link="r_shoulder_pitch_link"/>
    <origin xyz="0 -0.225 0.27" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="1.5" effort="120" velocity="20"/>
  </joint>
  <joint name="r_shoulder_roll_joint" type="revolute">
    <parent link="r_shoulder_pitch_link"/>
    <child link="r_shoulder_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.6" upper="0.3" effort="120" velocity="20"/>
  </joint>
  <joint name="r_shoulder_yaw_joint" type="revolute">
    <parent link="r_shoulder_roll_link"/>
    <child link="r_upper_arm_link"/>
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="60" velocity="20"/>
  </joint>
  <joint name="r_elbow_joint" type="revolute">
    <parent link="r_upper_arm_link"/>
    <child link="r_forearm_link"/>
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0" effort="80" velocity="20"/>
  </joint>
  <joint name="r_wrist_yaw_joint" type="revolute">
    <parent link="r_forearm_link"/>
    <child link="r_hand"/>
    <origin xyz="0 0 -0.18" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="15" velocity="20"/>
  </joint>
  <joint name="r_hip_yaw_joint" type="revolute">
    <parent link="pelvis"/>
    <child link="r_hip_yaw_link"/>
    <origin xyz="0 -0.09 -0.06" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="100" velocity="6"/>
  </joint>
  <joint name="r_hip_roll_joint" type="revolute">
    <parent link="r_hip_yaw_link"/>
    <child link="r_hip_roll_link"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="100" velocity="6"/>
  </joint>
  <joint name="r_hip_pitch_joint" type="revolute">
    <parent link="r_hip_roll_link"/>
    <child link="r_thigh_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="0.6" effort="100" velocity="6"/>
  </joint>
  <joint name="r_knee_joint" type="revolute">
    <parent link="r_thigh_link"/>
    <child link="r_shin_link"/>
    <origin xyz="0 0 -0.32" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.2" effort="100" velocity="6"/>
  </joint>
  <joint name="r_ankle_pitch_joint" type="revolute">
    <parent link="r_shin_link"/>
    <child link="r_ankle_pitch_link"/>
    <origin xyz="0 0 -0.32" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" effort="100" velocity="6"/>
  </joint>
  <joint name="r_ankle_roll_joint" type="revolute">
    <parent link="r_ankle_pitch_link"/>
    <child link="r_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.4" effort="100" velocity="6"/>
  </joint>
  <joint name="l_shoulder_pitch_joint" type="revolute">
    <parent link="chest"/>
    <child link="l_shoulder_pitch_link"/>
    <origin xyz="0 0.225 0.27" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="1.5" effort="120" velocity="20"/>
  </joint>
  <joint name="l_shoulder_roll_joint" type="revolute">
    <parent link="l_shoulder_pitch_link"/>
    <child link="l_shoulder_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.3" upper="1.6" effort="120" velocity="20"/>
  </joint>
  <joint name="l_shoulder_yaw_joint" type="revolute">
    <parent link="l_shoulder_roll_link"/>
    <child link="l_upper_arm_link"/>
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="60" velocity="20"/>
  </joint>
  <joint name="l_elbow_joint" type="revolute">
    <parent link="l_upper_arm_link"/>
    <child link="l_forearm_link"/>
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0" effort="80" velocity="20"/>
  </joint>
  <joint name="l_wrist_yaw_joint" type="revolute">
    <parent link="l_forearm_link"/>
    <child link="l_hand"/>
    <origin xyz="0 0 -0.18" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="15" velocity="20"/>
  </joint>
  <joint name="l_hip_yaw_joint" type="revolute">
    <parent link="pelvis"/>
    <child link="l_hip_yaw_link"/>
    <origin xyz="0 0.09 -0.06" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="100" velocity="6"/>
  </joint>
  <joint name="l_hip_roll_joint" type="revolute">
    <parent link="l_hip_yaw_link"/>
    <child link="l_hip_roll_link"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="100" velocity="6"/>
  </joint>
  <joint name="l_hip_pitch_joint" type="revolute">
    <parent link="l_hip_roll_link"/>
    <child link="l_thigh_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="0.6" effort="100" velocity="6"/>
  </joint>
  <joint name="l_knee_joint" type="revolute">
    <parent link="l_thigh_link"/>
    <child link="l_shin_link"/>
    <origin xyz="0 0 -0.32" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.2" effort="100" velocity="6"/>
  </joint>
  <joint name="l_ankle_pitch_joint" type="revolute">
    <parent link="l_shin_link"/>
    <child link="l_ankle_pitch_link"/>
    <origin xyz="0 0 -0.32" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" effort="100" velocity="6"/>
  </joint>
  <joint name="l_ankle_roll_joint" type="revolute">
    <parent link="l_ankle_pitch_link"/>
    <child link="l_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.4" effort="100" velocity="6"/>
  </joint>
</robot>
