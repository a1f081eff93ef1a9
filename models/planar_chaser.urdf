<?xml version="1.0"?>
<!-- Planar 3R chaser of method.md section 6: 200 kg base, links 1.0/1.0/0.5 m, 10/10/5 kg.
     All joint axes along z; link inertias are thin rods (r = 0.05 m) about their mid-point. -->
<robot name="planar_chaser">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="200"/>
      <inertia ixx="30" ixy="0" ixz="0" iyy="30" iyz="0" izz="40"/>
    </inertial>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.0125" ixy="0" ixz="0" iyy="0.840" iyz="0" izz="0.840"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.0125" ixy="0" ixz="0" iyy="0.840" iyz="0" izz="0.840"/>
    </inertial>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.00625" ixy="0" ixz="0" iyy="0.107" iyz="0" izz="0.107"/>
    </inertial>
  </link>
  <link name="tip"/>
  <joint name="joint1" type="revolute">
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="link1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="2"/>
  </joint>
  <joint name="joint2" type="revolute">
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <parent link="link1"/>
    <child link="link2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="2"/>
  </joint>
  <joint name="joint3" type="revolute">
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <parent link="link2"/>
    <child link="link3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="2"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <parent link="link3"/>
    <child link="tip"/>
  </joint>
</robot>
