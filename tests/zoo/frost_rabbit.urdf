<?xml version="1.0"?>
<!-- Test robot of the zoo, written for this toolkit in the style of MATLAB/FROST-era
     RABBIT models: CamelCase names without leg indices (Left/Right), the planar base as
     three explicit joints with their own names, every axis 0 1 0 (knee flexion positive
     in the file's angles), knee limits in the file's angles, no materials. The physics is
     the bundled rabbit5's (torso 12 kg, 1.33 kg m^2, CoM 0.24 m above the hip; thighs
     6.8 kg, 0.47 kg m^2, 0.11 m below the hip, 0.4 m; shins 3.2 kg, 0.20 kg m^2, 0.24 m
     below the knee, 0.4 m). The TOML names the roles; theta comes from the kinematics. -->
<robot name="frost_rabbit">
  <link name="World"/>
  <link name="BaseX"/>
  <link name="BaseZ"/>
  <link name="Torso">
    <inertial>
      <origin xyz="0 0 0.24" rpy="0 0 0"/>
      <mass value="12.0"/>
      <inertia ixx="1.33" ixy="0.0" ixz="0.0" iyy="1.33" iyz="0.0" izz="0.01"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.315" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.63"/></geometry>
    </visual>
  </link>
  <link name="LeftThigh">
    <inertial>
      <origin xyz="0 0 -0.11" rpy="0 0 0"/>
      <mass value="6.8"/>
      <inertia ixx="0.47" ixy="0.0" ixz="0.0" iyy="0.47" iyz="0.0" izz="0.01"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.4"/></geometry>
    </visual>
  </link>
  <link name="LeftShin">
    <inertial>
      <origin xyz="0 0 -0.24" rpy="0 0 0"/>
      <mass value="3.2"/>
      <inertia ixx="0.2" ixy="0.0" ixz="0.0" iyy="0.2" iyz="0.0" izz="0.01"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.4"/></geometry>
    </visual>
  </link>
  <link name="RightThigh">
    <inertial>
      <origin xyz="0 0 -0.11" rpy="0 0 0"/>
      <mass value="6.8"/>
      <inertia ixx="0.47" ixy="0.0" ixz="0.0" iyy="0.47" iyz="0.0" izz="0.01"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.4"/></geometry>
    </visual>
  </link>
  <link name="RightShin">
    <inertial>
      <origin xyz="0 0 -0.24" rpy="0 0 0"/>
      <mass value="3.2"/>
      <inertia ixx="0.2" ixy="0.0" ixz="0.0" iyy="0.2" iyz="0.0" izz="0.01"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.4"/></geometry>
    </visual>
  </link>
  <link name="LeftToe"/>
  <link name="RightToe"/>
  <joint name="BasePosX" type="prismatic">
    <parent link="World"/>
    <child link="BaseX"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-100" upper="100" effort="150" velocity="20"/>
  </joint>
  <joint name="BasePosZ" type="prismatic">
    <parent link="BaseX"/>
    <child link="BaseZ"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-100" upper="100" effort="150" velocity="20"/>
  </joint>
  <joint name="BaseRotY" type="continuous">
    <parent link="BaseZ"/>
    <child link="Torso"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="LeftHip" type="revolute">
    <parent link="Torso"/>
    <child link="LeftThigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="150" velocity="20"/>
  </joint>
  <joint name="LeftKnee" type="revolute">
    <parent link="LeftThigh"/>
    <child link="LeftShin"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="3.14159" effort="150" velocity="20"/>
  </joint>
  <joint name="LeftAnkle" type="fixed">
    <parent link="LeftShin"/>
    <child link="LeftToe"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
  </joint>
  <joint name="RightHip" type="revolute">
    <parent link="Torso"/>
    <child link="RightThigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="150" velocity="20"/>
  </joint>
  <joint name="RightKnee" type="revolute">
    <parent link="RightThigh"/>
    <child link="RightShin"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="3.14159" effort="150" velocity="20"/>
  </joint>
  <joint name="RightAnkle" type="fixed">
    <parent link="RightShin"/>
    <child link="RightToe"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
  </joint>
</robot>
