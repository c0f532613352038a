# Test model (see branching.urdf): tilted rotors off the base plane, all joint types.
name: branching
urdf: branching.urdf
base_link: base_link
tip_link: tip
rotor_defaults: {thrust_constant: 1.2e-5, moment_constant: 2.0e-7, min_speed: 0, max_speed: 1200}
rotors:
  - {position: [0.2, 0.05, 0.03], axis: [0.1, 0, 1], spin: 1}
  - {position: [-0.05, -0.2, 0.02], axis: [0, -0.1, 1], spin: -1}
  - {position: [-0.2, 0.0, 0.01], axis: [-0.1, 0.05, 1], spin: 1}
  - {position: [0.0, 0.21, 0.0], axis: [0, 0.1, 1], spin: -1}
joint_torque_limits:
  hinge_a: 3.0
