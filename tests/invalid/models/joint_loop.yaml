# Joints that form a loop beside the tree.
# expect: the joints form a loop through link
# expect: (the joints must make the links a tree)
urdf: ../../data/models/joint_loop.urdf
base_link: base_link
tip_link: tip
rotor_defaults: {thrust_constant: 1.4e-5, moment_constant: 2.3e-7, min_speed: 0, max_speed: 1070}
rotors:
  - {position: [0.25, 0, 0], spin: 1}
  - {position: [0, -0.25, 0], spin: -1}
  - {position: [-0.25, 0, 0], spin: 1}
  - {position: [0, 0.25, 0], spin: -1}
