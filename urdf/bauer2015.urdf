<?xml version="1.0"?>
<!--
  Planar three-link biped of Bauer, Roemer, Fidlin, Seemann (2015), "Optimization of energy
  efficiency of walking bipedal robots by use of elastic couplings in the form of mechanical
  springs", Nonlinear Dynamics. Parameters: Table 1 (1.80 m, 80 kg; trunk and two kneeless
  legs with point feet; two hip actuators).

  Generalized coordinates (Pinocchio nq = nv = 5), in this order:
    base_x      prismatic along world x (walking direction)           [m]
    base_z      prismatic along world z (up)                          [m]
    base_pitch  absolute trunk angle from vertical (paper q3)         [rad]
    hip_1       trunk -> leg 1 angle, paper q1 = hip_1 + pi           [rad]
    hip_2       trunk -> leg 2 angle, paper q2 = hip_2 + pi           [rad]
  All rotation axes are 0 -1 0: angles are counterclockwise seen with +x to the right and
  +z up. Zero pose: trunk upright, both legs straight down. The base frame is the hip.
  Distances r_t, r_l are measured from the hip along the body. The links world,
  base_x_link and base_z_link are massless virtual links of the planar floating base.
  Regenerate with robot.biped_parameters.write_urdf (yields the same Pinocchio model).
-->
<robot name="bauer2015">
  <material name="trunk_grey"><color rgba="0.6 0.6 0.65 1.0"/></material>
  <material name="leg1_blue"><color rgba="0.2 0.4 0.8 1.0"/></material>
  <material name="leg2_orange"><color rgba="0.9 0.5 0.1 1.0"/></material>

  <link name="world"/>
  <link name="base_x_link"/>
  <link name="base_z_link"/>

  <!-- Trunk: m_t = 48.2 kg, J_t = 3.09 kg m^2, r_t = 0.289 m, l_t = 0.533 m.
       izz (about the trunk axis, out of the walking plane) from a 0.18 x 0.30 m box. -->
  <link name="trunk">
    <inertial>
      <origin xyz="0 0 0.289" rpy="0 0 0"/>
      <mass value="48.2"/>
      <inertia ixx="3.09" ixy="0" ixz="0" iyy="3.09" iyz="0" izz="0.49164"/>
    </inertial>
    <visual name="trunk_box">
      <origin xyz="0 0 0.2665" rpy="0 0 0"/>
      <geometry><box size="0.18 0.3 0.533"/></geometry>
      <material name="trunk_grey"/>
    </visual>
  </link>

  <!-- Legs: m_l = 15.9 kg, J_l = 1.29 kg m^2 about the CoM, r_l = 0.335 m, l_l = 0.892 m.
       izz (about the leg axis) from a solid cylinder of radius 0.06 m. -->
  <link name="leg_1">
    <inertial>
      <origin xyz="0 0 -0.335" rpy="0 0 0"/>
      <mass value="15.9"/>
      <inertia ixx="1.29" ixy="0" ixz="0" iyy="1.29" iyz="0" izz="0.02862"/>
    </inertial>
    <visual name="leg_1_cylinder">
      <origin xyz="0 0 -0.446" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.892"/></geometry>
      <material name="leg1_blue"/>
    </visual>
  </link>
  <link name="foot_1">
    <visual name="foot_1_sphere">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
      <material name="leg1_blue"/>
    </visual>
  </link>
  <link name="leg_2">
    <inertial>
      <origin xyz="0 0 -0.335" rpy="0 0 0"/>
      <mass value="15.9"/>
      <inertia ixx="1.29" ixy="0" ixz="0" iyy="1.29" iyz="0" izz="0.02862"/>
    </inertial>
    <visual name="leg_2_cylinder">
      <origin xyz="0 0 -0.446" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.892"/></geometry>
      <material name="leg2_orange"/>
    </visual>
  </link>
  <link name="foot_2">
    <visual name="foot_2_sphere">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
      <material name="leg2_orange"/>
    </visual>
  </link>

  <!-- Planar floating base at the hip: prismatic x, prismatic z, then pitch. -->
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
    <parent link="base_z_link"/><child link="trunk"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit effort="10000" velocity="1000" lower="-6.283185307179586" upper="6.283185307179586"/>
  </joint>

  <!-- Hips: revolute with wide limits (not continuous, so that nq stays 5). -->
  <joint name="hip_1" type="revolute">
    <parent link="trunk"/><child link="leg_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit effort="10000" velocity="1000" lower="-6.283185307179586" upper="6.283185307179586"/>
  </joint>
  <joint name="foot_1_joint" type="fixed">
    <parent link="leg_1"/><child link="foot_1"/>
    <origin xyz="0 0 -0.892" rpy="0 0 0"/>
  </joint>
  <joint name="hip_2" type="revolute">
    <parent link="trunk"/><child link="leg_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit effort="10000" velocity="1000" lower="-6.283185307179586" upper="6.283185307179586"/>
  </joint>
  <joint name="foot_2_joint" type="fixed">
    <parent link="leg_2"/><child link="foot_2"/>
    <origin xyz="0 0 -0.892" rpy="0 0 0"/>
  </joint>
</robot>
