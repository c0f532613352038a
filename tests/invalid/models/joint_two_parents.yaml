# A link that two joints claim as their child.
# expect: joint_two_parents.urdf:34: joint 'joint_3': link 'tip' is already the child of joint 'joint_2'
urdf: ../../data/models/joint_two_parents.urdf
base_link: base_link
tip_link: tip
rotor_defaults: {thrust_constant: 1.4e-5, moment_constant: 2.3e-7, min_speed: 0, max_speed: 1070}
rotors:
  - {position: [0.25, 0, 0], spin: 1}
  - {position: [0, -0.25, 0], spin: -1}
  - {position: [-0.25, 0, 0], spin: 1}
  - {position: [0, 0.25, 0], spin: -1}
