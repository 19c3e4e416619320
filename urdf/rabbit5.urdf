<?xml version="1.0"?>
<!--
  RABBIT, a planar five-link biped: torso, two femurs (thighs), two tibias (shanks), point
  feet, four actuators (hips, knees). Parameters: Chevallereau, Abba, Aoustin, Plestan,
  Westervelt, Canudas-de-Wit, Grizzle, "RABBIT: a testbed for advanced control theory",
  IEEE Control Systems Magazine 23(5), 2003, Table 1 (also Westervelt et al., Feedback
  Control of Dynamic Bipedal Robot Locomotion, 2007, Table 6.3):
    torso 12 kg, 0.63 m, inertia 1.33 kg m^2 about its CoM, CoM 0.24 m above the hip;
    femur 6.8 kg, 0.4 m, 0.47 kg m^2, CoM 0.11 m below the hip;
    tibia 3.2 kg, 0.4 m, 0.20 kg m^2, CoM 0.24 m below the knee. Total 32 kg.
  The magazine article itself could not be consulted here; the values agree with a public
  RABBIT parameter file (RabbitParam.m: 12 / 6.8 / 3.2 kg, 0.63 / 0.4 / 0.4 m, 1.33 / 0.47 /
  0.20 kg m^2, CoM 0.24 / 0.11 / 0.24 m). Note that Westervelt, Grizzle, Koditschek (IEEE TAC
  2003) used a different RABBIT model (torso 20 kg, 2.22 kg m^2, ...).

  Coordinates (nq = nv = 7): base_x, base_z, base_pitch (torso angle, counterclockwise),
  hip_1, knee_1, hip_2, knee_2. All axes 0 -1 0 (counterclockwise seen with +x to the
  right, +z up). Zero pose: torso upright, legs straight down. Knee flexion is negative
  (the shank swings back). The description (roles, theta, limits) is rabbit5.toml.
-->
<robot name="rabbit5">
  <material name="torso_grey"><color rgba="0.6 0.6 0.65 1.0"/></material>
  <material name="leg1_blue"><color rgba="0.2 0.4 0.8 1.0"/></material>
  <material name="leg2_orange"><color rgba="0.9 0.5 0.1 1.0"/></material>

  <link name="world"/>
  <link name="base_x_link"/>
  <link name="base_z_link"/>
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0.24" rpy="0 0 0"/>
      <mass value="12.0"/>
      <inertia ixx="1.33" ixy="0" ixz="0" iyy="1.33" iyz="0" izz="0.05"/>
    </inertial>
    <visual name="torso_box">
      <origin xyz="0 0 0.315" rpy="0 0 0"/>
      <geometry><box size="0.12 0.2 0.63"/></geometry>
      <material name="torso_grey"/>
    </visual>
  </link>
  <link name="femur_1">
    <inertial>
      <origin xyz="0 0 -0.11" rpy="0 0 0"/>
      <mass value="6.8"/>
      <inertia ixx="0.47" ixy="0" ixz="0" iyy="0.47" iyz="0" izz="0.01"/>
    </inertial>
    <visual name="femur_1_cylinder">
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.4"/></geometry>
      <material name="leg1_blue"/>
    </visual>
  </link>
  <link name="tibia_1">
    <inertial>
      <origin xyz="0 0 -0.24" rpy="0 0 0"/>
      <mass value="3.2"/>
      <inertia ixx="0.20" ixy="0" ixz="0" iyy="0.20" iyz="0" izz="0.005"/>
    </inertial>
    <visual name="tibia_1_cylinder">
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.4"/></geometry>
      <material name="leg1_blue"/>
    </visual>
  </link>
  <link name="foot_1"/>
  <link name="femur_2">
    <inertial>
      <origin xyz="0 0 -0.11" rpy="0 0 0"/>
      <mass value="6.8"/>
      <inertia ixx="0.47" ixy="0" ixz="0" iyy="0.47" iyz="0" izz="0.01"/>
    </inertial>
    <visual name="femur_2_cylinder">
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.4"/></geometry>
      <material name="leg2_orange"/>
    </visual>
  </link>
  <link name="tibia_2">
    <inertial>
      <origin xyz="0 0 -0.24" rpy="0 0 0"/>
      <mass value="3.2"/>
      <inertia ixx="0.20" ixy="0" ixz="0" iyy="0.20" iyz="0" izz="0.005"/>
    </inertial>
    <visual name="tibia_2_cylinder">
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.4"/></geometry>
      <material name="leg2_orange"/>
    </visual>
  </link>
  <link name="foot_2"/>

  <joint name="base_x" type="prismatic">
    <parent link="world"/><child link="base_x_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit effort="10000" velocity="1000" lower="-1000" upper="1000"/>
  </joint>
  <joint name="base_z" type="prismatic">
    <parent link="base_x_link"/><child link="base_z_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit effort="10000" velocity="1000" lower="-1000" upper="1000"/>
  </joint>
  <joint name="base_pitch" type="revolute">
    <parent link="base_z_link"/><child link="torso"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit effort="10000" velocity="1000" lower="-6.283185307179586" upper="6.283185307179586"/>
  </joint>
  <joint name="hip_1" type="revolute">
    <parent link="torso"/><child link="femur_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit effort="150" velocity="100" lower="-6.283185307179586" upper="6.283185307179586"/>
  </joint>
  <joint name="knee_1" type="revolute">
    <parent link="femur_1"/><child link="tibia_1"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit effort="150" velocity="100" lower="-3.14159" upper="0.0"/>
  </joint>
  <joint name="foot_1_joint" type="fixed">
    <parent link="tibia_1"/><child link="foot_1"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
  </joint>
  <joint name="hip_2" type="revolute">
    <parent link="torso"/><child link="femur_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit effort="150" velocity="100" lower="-6.283185307179586" upper="6.283185307179586"/>
  </joint>
  <joint name="knee_2" type="revolute">
    <parent link="femur_2"/><child link="tibia_2"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit effort="150" velocity="100" lower="-3.14159" upper="0.0"/>
  </joint>
  <joint name="foot_2_joint" type="fixed">
    <parent link="tibia_2"/><child link="foot_2"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
  </joint>
</robot>
