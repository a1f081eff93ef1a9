<?xml version="1.0"?>
<!-- A target whose collision box has a negative size. -->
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
        <box size="1.0 0.8 -0.6"/>
      </geometry>
    </collision>
  </link>
</robot>
