# A rotor position that is not a number.
# expect: rotor_position_nan.yaml:8:26: 'position' must be a finite number, got ".nan"
urdf: ../../../configs/models/quadrotor.urdf
base_link: base_link
tip_link: base_link
rotor_defaults: {thrust_constant: 1.4e-5, moment_constant: 2.3e-7, min_speed: 0, max_speed: 1070}
rotors:
  - {position: [0.25, 0, .nan], spin: 1}
