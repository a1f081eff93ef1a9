<?xml version="1.0" encoding="UTF-8"?>
<?xml-model href="urdf.xsd"?>
<!-- valid_chain3.urdf with every URDF feature urdf-rs reads and several it skips: the scan must
     refuse none of them. URDF 1.1, so quat_xyzw is read. -->
<robot name="corpus" version="1.1" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:property name="unused" value="not a number"/>
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="200"/>
      <inertia ixx="30" ixy="0" ixz="0" iyy="30" iyz="0" izz="40"/>
    </inertial>
    <visual name="body">
      <origin xyz="0 0 0" quat_xyzw="0 0 0 1"/>
      <geometry><mesh filename="package://corpus/base.stl" scale="0.001 0.001 0.001"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <geometry><cylinder radius="0.5" length="1"/></geometry>
    </collision>
  </link>
  <link name="l1">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
    <visual>
      <geometry><box size="1 0.1 0.1"/></geometry>
      <material name="red"><color rgba="1 0 0 1"/><texture filename="red.png"/></material>
    </visual>
    <visual><geometry><sphere radius="0.05"/></geometry></visual>
    <collision><geometry><capsule radius="0.05" length="1"/></geometry></collision>
    <![CDATA[ character data is skipped ]]>
  </link>
  <link name="l2">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <link name="l3">
    <inertial>
      <origin xyz=" 0.5   0 0 "/>
      <mass value=" 1 "/>
      <inertia ixx="1e-2" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <link name="tip"/>
  <joint name="j1" type="revolute">
    <origin xyz="1 0 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="l1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="2"/>
    <dynamics damping="0.1" friction="0"/>
    <safety_controller soft_lower_limit="-3" soft_upper_limit="3" k_position="10" k_velocity="1"/>
    <calibration rising="0.1"/>
  </joint>
  <joint name="j2" type="continuous">
    <origin xyz="1 0 0"/>
    <parent link="l1"/>
    <child link="l2"/>
    <axis xyz="0 0 2"/>
    <mimic joint="j1" multiplier="1" offset="0"/>
  </joint>
  <joint name="j3" type="prismatic">
    <origin xyz="1 0 0" rpy="0 0 0"/>
    <parent link="l2"/>
    <child link="l3"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="100" velocity="2"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <parent link="l3"/>
    <child link="tip"/>
  </joint>
  <transmission name="t1">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="j1"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="m1"><mechanicalReduction>50</mechanicalReduction></actuator>
  </transmission>
  <gazebo reference="l1"><material>Gazebo/Grey</material><mu1 value="0.2"/></gazebo>
</robot>
