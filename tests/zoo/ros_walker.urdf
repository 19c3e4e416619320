<?xml version="1.0"?>
<!-- Test robot of the zoo, written for this toolkit in the style of a ROS description
     exported from CAD: no base joints (base_link is the trunk, the root), each body's mass
     on a part welded to its link, hip limits, ROS transmissions, materials, and no foot
     frames (the TOML gives the feet as points on the legs). The physics is the bundled
     bauer2015's. -->
<robot name="ros_walker">
  <material name="grey"><color rgba="0.5 0.5 0.55 1"/></material>
  <material name="red"><color rgba="0.8 0.2 0.2 1"/></material>
  <material name="green"><color rgba="0.2 0.7 0.3 1"/></material>
  <link name="base_link"/>
  <link name="torso_shell">
    <inertial>
      <origin xyz="0 0 0.289" rpy="0 0 0"/>
      <mass value="48.2"/>
      <inertia ixx="3.09" ixy="0" ixz="0" iyy="3.09" iyz="0" izz="0.5"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.27" rpy="0 0 0"/>
      <geometry><box size="0.2 0.3 0.54"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="torso_shell_joint" type="fixed">
    <parent link="base_link"/>
    <child link="torso_shell"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="leg_1_link"/>
  <link name="leg_1_shell">
    <inertial>
      <origin xyz="0 0 -0.335" rpy="0 0 0"/>
      <mass value="15.9"/>
      <inertia ixx="1.29" ixy="0" ixz="0" iyy="1.29" iyz="0" izz="0.03"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.446" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.892"/></geometry>
      <material name="red"/>
    </visual>
  </link>
  <joint name="leg_1_shell_joint" type="fixed">
    <parent link="leg_1_link"/>
    <child link="leg_1_shell"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="leg_2_link"/>
  <link name="leg_2_shell">
    <inertial>
      <origin xyz="0 0 -0.335" rpy="0 0 0"/>
      <mass value="15.9"/>
      <inertia ixx="1.29" ixy="0" ixz="0" iyy="1.29" iyz="0" izz="0.03"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.446" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.892"/></geometry>
      <material name="green"/>
    </visual>
  </link>
  <joint name="leg_2_shell_joint" type="fixed">
    <parent link="leg_2_link"/>
    <child link="leg_2_shell"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="hip_joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="leg_1_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.57" upper="1.57" effort="150" velocity="10"/>
  </joint>
  <joint name="hip_joint_2" type="revolute">
    <parent link="base_link"/>
    <child link="leg_2_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.57" upper="1.57" effort="150" velocity="10"/>
  </joint>
  <transmission name="hip_1_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="hip_joint_1"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="hip_1_motor">
      <hardwareInterface>EffortJointInterface</hardwareInterface>
      <mechanicalReduction>100</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="hip_2_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="hip_joint_2"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="hip_2_motor">
      <hardwareInterface>EffortJointInterface</hardwareInterface>
      <mechanicalReduction>100</mechanicalReduction>
    </actuator>
  </transmission>
</robot>
