<?xml version="1.0"?>
<!-- The paper's quadrotor without the arm: one rigid body, base link frame at its centre of mass.
     Rotors are in quadrotor.yaml. -->
<robot name="quadrotor">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.02569" ixy="0" ixz="0" iyy="0.02569" iyz="0" izz="0.04517"/>
    </inertial>
  </link>
  <!-- Where a payload or a tool would be held (massless frame). -->
  <joint name="payload_joint" type="fixed">
    <parent link="base_link"/>
    <child link="payload_hook"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
  </joint>
  <link name="payload_hook"/>
</robot>
