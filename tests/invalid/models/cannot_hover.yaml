# max_speed 100 rad/s: 4 * 1.4e-5 * 100^2 = 0.56 N of thrust at most, below the weight.
# expect: cannot_hover.yaml: the rotors cannot hover the robot
# expect: is 0.56 N, below its weight
urdf: ../../../configs/models/quadrotor.urdf
base_link: base_link
tip_link: base_link
rotor_defaults: {thrust_constant: 1.4e-5, moment_constant: 2.3e-7, min_speed: 0, max_speed: 100}
rotors:
  - {position: [0.25, 0, 0], spin: 1}
  - {position: [0, -0.25, 0], spin: -1}
  - {position: [-0.25, 0, 0], spin: 1}
  - {position: [0, 0.25, 0], spin: -1}
