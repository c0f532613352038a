# A NaN mass in the URDF: named with its link and line, not "mass matrix not positive definite".
# expect: nan_mass.yaml:4:7: in the URDF named here
# expect: nan_mass.urdf:12: link 'tip': <mass value> must be finite numbers, got 'nan'
urdf: ../../data/models/nan_mass.urdf
base_link: base_link
tip_link: tip
rotor_defaults: {thrust_constant: 1.4e-5, moment_constant: 2.3e-7, min_speed: 0, max_speed: 1070}
rotors:
  - {position: [0.25, 0, 0], spin: 1}
  - {position: [0, -0.25, 0], spin: -1}
  - {position: [-0.25, 0, 0], spin: 1}
  - {position: [0, 0.25, 0], spin: -1}
