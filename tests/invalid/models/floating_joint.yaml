# A model YAML over floating_joint.urdf, for the CLI's bad-input tests.
urdf: ../../data/models/floating_joint.urdf
base_link: base_link
tip_link: payload
rotor_defaults: {thrust_constant: 1.4e-5, moment_constant: 2.3e-7, min_speed: 0, max_speed: 1070}
rotors:
  - {position: [0.25, 0, 0], spin: 1}
  - {position: [0, -0.25, 0], spin: -1}
  - {position: [-0.25, 0, 0], spin: 1}
  - {position: [0, 0.25, 0], spin: -1}
# expect: joint 'loose' (child link 'payload') has unsupported type 'floating'
