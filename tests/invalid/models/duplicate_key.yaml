# A key given twice: the second must not silently win (or lose).
# expect: duplicate_key.yaml:6:1: duplicate key 'base_link' (first given at 
# expect: duplicate_key.yaml:5:1)
urdf: ../../../configs/models/quadrotor.urdf
base_link: base_link
base_link: rotor_1
tip_link: base_link
rotor_defaults: {thrust_constant: 1.4e-5, moment_constant: 2.3e-7, min_speed: 0, max_speed: 1070}
rotors:
  - {position: [0.25, 0, 0], spin: 1}
  - {position: [0, -0.25, 0], spin: -1}
  - {position: [-0.25, 0, 0], spin: 1}
  - {position: [0, 0.25, 0], spin: -1}
