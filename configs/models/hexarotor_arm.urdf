<?xml version="1.0"?>
<!-- A larger hexarotor (base link frame at the vehicle's centre of mass, z up) with a 3-DoF arm:
     shoulder pitch, elbow pitch and wrist roll, and a 0.05 kg gripper. Reach of the gripper tip
     from the centre at r = (pi/2, 0, 0): 0.71 m, more than twice the rotor radius 0.3 m.
     Rotors and their constants are in hexarotor_arm.yaml. -->
<robot name="hexarotor_arm">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.2"/>
      <inertia ixx="0.045" ixy="0" ixz="0" iyy="0.045" iyz="0" izz="0.085"/>
    </inertial>
  </link>

  <joint name="shoulder" type="revolute">
    <parent link="base_link"/>
    <child link="upper_arm"/>
    <origin xyz="0.08 0 -0.08" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.8" upper="3.0" effort="4.0" velocity="4.0"/>
  </joint>
  <link name="upper_arm">
    <inertial>
      <!-- 0.15 kg, 0.2 m carbon tube with the elbow servo at its end -->
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="5.0e-4" ixy="0" ixz="0" iyy="5.0e-4" iyz="0" izz="1.0e-5"/>
    </inertial>
  </link>

  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="2.5" velocity="5.0"/>
  </joint>
  <link name="forearm">
    <inertial>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="3.24e-4" ixy="0" ixz="0" iyy="3.24e-4" iyz="0" izz="8.0e-6"/>
    </inertial>
  </link>

  <joint name="wrist" type="revolute">
    <parent link="forearm"/>
    <child link="wrist_link"/>
    <origin xyz="0 0 0.18" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1.5" velocity="6.0"/>
  </joint>
  <link name="wrist_link">
    <inertial>
      <origin xyz="0.005 0 0.02" rpy="0 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="2.0e-5" ixy="0" ixz="0" iyy="2.0e-5" iyz="0" izz="1.5e-5"/>
    </inertial>
  </link>

  <joint name="gripper_joint" type="fixed">
    <parent link="wrist_link"/>
    <child link="gripper"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
  </joint>
  <link name="gripper">
    <inertial>
      <origin xyz="0 0.01 0.03" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1.0e-5" ixy="0" ixz="0" iyy="1.0e-5" iyz="0" izz="6.0e-6"/>
    </inertial>
  </link>

  <joint name="gripper_tip_joint" type="fixed">
    <parent link="gripper"/>
    <child link="gripper_tip"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
  </joint>
  <link name="gripper_tip"/>
</robot>
