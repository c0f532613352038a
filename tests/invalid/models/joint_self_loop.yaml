# A joint whose parent is its child: named with its line, not a leak (fuzz finding).
# expect: joint_self_loop.urdf:28: joint 'joint_2': its parent and its child are the same link 'tip'
urdf: ../../data/models/joint_self_loop.urdf
base_link: base_link
tip_link: tip
rotor_defaults: {thrust_constant: 1.4e-5, moment_constant: 2.3e-7, min_speed: 0, max_speed: 1070}
rotors:
  - {position: [0.25, 0, 0], spin: 1}
  - {position: [0, -0.25, 0], spin: -1}
  - {position: [-0.25, 0, 0], spin: 1}
  - {position: [0, 0.25, 0], spin: -1}
