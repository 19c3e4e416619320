<?xml version="1.0"?>
<!-- Test robot of the zoo, written for this toolkit in the style Drake users write planar
     walkers: one `planar` base joint (normal 0 1 0), joint axes 0 1 0, continuous hips,
     <limit> with an effort only, Drake transmissions, no materials. The physics is the
     bundled bauer2015's (trunk 48.2 kg, 3.09 kg m^2 about the y axis at 0.289 m above the
     hip; legs 15.9 kg, 1.29 kg m^2 at 0.335 m below it, 0.892 m long). -->
<robot name="drake_walker" xmlns:drake="http://drake.mit.edu">
  <link name="world"/>
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0.289"/>
      <mass value="48.2"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="3.09" iyz="0" izz="1"/>
    </inertial>
    <visual><origin xyz="0 0 0.27"/><geometry><box size="0.2 0.3 0.54"/></geometry></visual>
  </link>
  <joint name="planar" type="planar">
    <parent link="world"/>
    <child link="torso"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="left_leg">
    <inertial>
      <origin xyz="0 0 -0.335"/>
      <mass value="15.9"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1.29" iyz="0" izz="0.03"/>
    </inertial>
    <visual><origin xyz="0 0 -0.446"/><geometry><cylinder radius="0.03" length="0.892"/></geometry></visual>
  </link>
  <link name="right_leg">
    <inertial>
      <origin xyz="0 0 -0.335"/>
      <mass value="15.9"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1.29" iyz="0" izz="0.03"/>
    </inertial>
    <visual><origin xyz="0 0 -0.446"/><geometry><cylinder radius="0.03" length="0.892"/></geometry></visual>
  </link>
  <joint name="left_hip" type="continuous">
    <parent link="torso"/>
    <child link="left_leg"/>
    <axis xyz="0 1 0"/>
    <limit effort="200"/>
  </joint>
  <joint name="right_hip" type="continuous">
    <parent link="torso"/>
    <child link="right_leg"/>
    <axis xyz="0 1 0"/>
    <limit effort="200"/>
  </joint>
  <link name="left_foot"/>
  <joint name="left_ankle_weld" type="fixed">
    <parent link="left_leg"/><child link="left_foot"/><origin xyz="0 0 -0.892"/>
  </joint>
  <link name="right_foot"/>
  <joint name="right_ankle_weld" type="fixed">
    <parent link="right_leg"/><child link="right_foot"/><origin xyz="0 0 -0.892"/>
  </joint>
  <transmission name="left_hip_transmission" type="SimpleTransmission">
    <actuator name="left_hip_motor"><drake:gear_ratio value="1.0"/></actuator>
    <joint name="left_hip"/>
  </transmission>
  <transmission name="right_hip_transmission" type="SimpleTransmission">
    <actuator name="right_hip_motor"><drake:gear_ratio value="1.0"/></actuator>
    <joint name="right_hip"/>
  </transmission>
</robot>
