# "rotor_default" is not a key: the loader must suggest rotor_defaults.
urdf: ../../../configs/models/quadrotor.urdf
base_link: base_link
tip_link: base_link
rotor_default: {thrust_constant: 1.4e-5}
rotors:
  - {position: [0.25, 0, 0], spin: 1}
# expect: bad_key.yaml:5:1: unknown key 'rotor_default'
# expect: did you mean 'rotor_defaults'?
