<?xml version="1.0"?>
<!-- The paper's prototype (shared/paper/aerial-pick-and-place-nmpc.txt §II, §IV-A): a 3DR-class
     quadrotor (base link frame at the vehicle's centre of mass, z up) with a 2-DoF pitch arm
     hanging below the front and a 0.03 kg gripper. Reach of the gripper tip from the centre
     at r = (pi/2, 0): 0.53 m, more than twice the rotor arm length l = 0.25 m.
     Rotors and their constants are in quadrotor_arm.yaml. -->
<robot name="quadrotor_arm">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.02569" ixy="0" ixz="0" iyy="0.02569" iyz="0" izz="0.04517"/>
    </inertial>
  </link>

  <!-- Shoulder: 75..165 deg about y; at pi/2 link 1 points forward (+x). -->
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0.0732 0 -0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="1.309" upper="2.880" effort="2.5" velocity="5.0"/>
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0.0125 0 0.0875" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="4.17e-5" ixy="0" ixz="0" iyy="4.17e-5" iyz="0" izz="4.17e-5"/>
    </inertial>
  </link>

  <!-- Elbow: -90..180 deg about y. -->
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.025 0 0.175" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267948966" upper="3.141592653589793" effort="1.5" velocity="5.0"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0 0 0.11" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="4.17e-5" ixy="0" ixz="0" iyy="4.17e-5" iyz="0" izz="4.17e-5"/>
    </inertial>
  </link>

  <!-- 3D-printed gripper, 0.03 kg, rigidly on link 2 (merged into link 2 by the loader). -->
  <joint name="gripper_joint" type="fixed">
    <parent link="link_2"/>
    <child link="gripper"/>
    <origin xyz="0 0 0.22" rpy="0 0 0"/>
  </joint>
  <link name="gripper">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="5e-6" ixy="0" ixz="0" iyy="5e-6" iyz="0" izz="3e-6"/>
    </inertial>
  </link>

  <!-- Gripper tip: the point that must reach the object (a massless frame). -->
  <joint name="gripper_tip_joint" type="fixed">
    <parent link="gripper"/>
    <child link="gripper_tip"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
  </joint>
  <link name="gripper_tip"/>
</robot>
