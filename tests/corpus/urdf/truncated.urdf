<?xml version="1.0"?>
<!-- A file cut off in the middle of link l2. -->
<robot name="corpus">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="200"/>
      <inertia ixx="30" ixy="0" ixz="0" iyy="30" iyz="0" izz="40"/>
    </inertial>
  </link>
  <link name="l1">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <link name="l2">
   