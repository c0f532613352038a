# Names a URDF that does not exist.
urdf: no_such_robot.urdf
base_link: base_link
tip_link: base_link
rotors:
  - {position: [0.25, 0, 0], spin: 1, thrust_constant: 1.4e-5, moment_constant: 2.3e-7, min_speed: 0, max_speed: 1000}
# expect: missing_urdf.yaml:2:
# expect: no_such_robot.urdf: cannot open URDF file
