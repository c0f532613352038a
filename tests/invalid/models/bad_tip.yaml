# tip_link misspelt: the loader must suggest gripper_tip.
urdf: ../../../configs/models/quadrotor_arm.urdf
base_link: base_link
tip_link: gripper_tpi
rotor_defaults: {thrust_constant: 1.4e-5, moment_constant: 2.3e-7, min_speed: 0, max_speed: 1070}
rotors:
  - {position: [0.25, 0, 0], spin: 1}
  - {position: [0, -0.25, 0], spin: -1}
  - {position: [-0.25, 0, 0], spin: 1}
  - {position: [0, 0.25, 0], spin: -1}
# expect: bad_tip.yaml:4:11: tip link 'gripper_tpi' is not a link
# expect: did you mean 'gripper_tip'?
