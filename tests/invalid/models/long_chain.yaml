# A chain of 300 joints: refused at the depth limit (256) before the walk could overflow the stack.
# expect: long_chain.urdf:
# expect: link 'l256': lies more than 256 joints below the root link
urdf: ../../data/models/long_chain.urdf
base_link: base_link
tip_link: base_link
rotor_defaults: {thrust_constant: 1.4e-5, moment_constant: 2.3e-7, min_speed: 0, max_speed: 1070}
rotors:
  - {position: [0.25, 0, 0], spin: 1}
  - {position: [0, -0.25, 0], spin: -1}
  - {position: [-0.25, 0, 0], spin: 1}
  - {position: [0, 0.25, 0], spin: -1}
