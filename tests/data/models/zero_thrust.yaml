# k_t = 0 (problems/model_zero_thrust.yaml).
urdf: ../../../configs/models/quadrotor.urdf
base_link: base_link
tip_link: base_link
rotor_defaults: {thrust_constant: 0, moment_constant: 2.3e-7, min_speed: 0, max_speed: 1070}
rotors:
  - {position: [0.25, 0, 0], spin: 1}
  - {position: [0, -0.25, 0], spin: -1}
  - {position: [-0.25, 0, 0], spin: 1}
  - {position: [0, 0.25, 0], spin: -1}
