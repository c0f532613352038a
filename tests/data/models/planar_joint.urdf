<?xml version="1.0"?>
<robot name="planar_joint">
  <link name="base_link">
    <inertial>
      <mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="slider" type="planar">
    <parent link="base_link"/>
    <child link="sled"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="sled">
    <inertial>
      <mass value="0.1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
</robot>
