<?xml version="1.0"?>
<!-- Test model exercising every supported joint type and a branching tree: base with an offset,
     rotated COM; a revolute chain with skew axes and rotated origins; a fixed link with mass in the
     middle of the chain; a continuous joint; a prismatic joint on a second branch. -->
<robot name="branching">
  <link name="base_link">
    <inertial>
      <origin xyz="0.01 -0.02 0.015" rpy="0.1 -0.2 0.3"/>
      <mass value="1.2"/>
      <inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.025" iyz="0.0015" izz="0.035"/>
    </inertial>
  </link>
  <joint name="hinge_a" type="revolute">
    <parent link="base_link"/>
    <child link="arm_a1"/>
    <origin xyz="0.05 0.02 -0.08" rpy="0.3 0.2 -0.1"/>
    <axis xyz="0.2 1 0.1"/>
    <limit lower="-2" upper="2" effort="3" velocity="5"/>
  </joint>
  <link name="arm_a1">
    <inertial>
      <origin xyz="0.01 0.0 0.09" rpy="0 0.1 0"/>
      <mass value="0.2"/>
      <inertia ixx="2e-4" ixy="1e-5" ixz="0" iyy="2.2e-4" iyz="0" izz="3e-5"/>
    </inertial>
  </link>
  <joint name="bracket_joint" type="fixed">
    <parent link="arm_a1"/>
    <child link="bracket"/>
    <origin xyz="0 0.01 0.15" rpy="0 0 0.5"/>
  </joint>
  <link name="bracket">
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/>
    </inertial>
  </link>
  <joint name="spinner" type="continuous">
    <parent link="bracket"/>
    <child link="arm_a2"/>
    <origin xyz="0.0 0 0.03" rpy="-0.2 0 0"/>
    <axis xyz="1 0 0.3"/>
    <limit effort="1" velocity="10"/>
  </joint>
  <link name="arm_a2">
    <inertial>
      <origin xyz="0.02 0.01 0.05" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="8e-5" ixy="0" ixz="0" iyy="7e-5" iyz="0" izz="2e-5"/>
    </inertial>
  </link>
  <joint name="slide_b" type="prismatic">
    <parent link="base_link"/>
    <child link="sled_b"/>
    <origin xyz="-0.05 0 -0.05" rpy="0 0.4 0"/>
    <axis xyz="0 0.3 1"/>
    <limit lower="-0.1" upper="0.1" effort="20" velocity="1"/>
  </joint>
  <link name="sled_b">
    <inertial>
      <origin xyz="0.0 0.02 -0.03" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="5e-5" ixy="0" ixz="0" iyy="6e-5" iyz="0" izz="4e-5"/>
    </inertial>
  </link>
  <joint name="tip_joint" type="fixed">
    <parent link="arm_a2"/>
    <child link="tip"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
  </joint>
  <link name="tip"/>
</robot>
