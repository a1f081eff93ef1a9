<?xml version="1.0"?>
<!-- The planar scenario's target as a single free rigid body (no joints): 150 kg box
     1.0 x 0.8 x 0.6 m, z principal axis, I_zz = 20.5 kg m^2. -->
<robot name="target_box">
  <link name="target">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="150"/>
      <inertia ixx="12.5" ixy="0" ixz="0" iyy="17.0" iyz="0" izz="20.5"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="1.0 0.8 0.6"/>
      </geometry>
    </collision>
  </link>
</robot>
