# joint_torque_limits names a joint that does not exist: the loader must suggest joint_2.
urdf: ../../../configs/models/quadrotor_arm.urdf
base_link: base_link
tip_link: gripper_tip
rotor_defaults: {thrust_constant: 1.4e-5, moment_constant: 2.3e-7, min_speed: 0, max_speed: 1070}
rotors:
  - {position: [0.25, 0, 0], spin: 1}
  - {position: [0, -0.25, 0], spin: -1}
  - {position: [-0.25, 0, 0], spin: 1}
  - {position: [0, 0.25, 0], spin: -1}
joint_torque_limits:
  joint_3: 1.0
# expect: 'joint_3' is not an actuated joint
# expect: did you mean 'joint_
