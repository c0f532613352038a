<?xml version="1.0"?>
<!-- A joint origin at infinity. -->
<robot name="inf_origin">
  <link name="base_link">
    <inertial>
      <mass value="1.4"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <link name="tip">
    <inertial>
      <mass value="0.01"/>
      <inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/>
    </inertial>
  </link>
  <joint name="tip_joint" type="fixed">
    <parent link="base_link"/>
    <child link="tip"/>
    <origin xyz="0 inf 0"/>
  </joint>
</robot>
