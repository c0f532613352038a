# The URDF named is a character device: refused by name, never read (it would never end).
# expect: urdf_device.yaml:4:7: in the URDF named here
# expect: '/dev/zero' is a character device, not a URDF file
urdf: /dev/zero
base_link: base_link
tip_link: base_link
rotor_defaults: {thrust_constant: 1.4e-5, moment_constant: 2.3e-7, min_speed: 0, max_speed: 1070}
rotors:
  - {position: [0.25, 0, 0], spin: 1}
  - {position: [0, -0.25, 0], spin: -1}
  - {position: [-0.25, 0, 0], spin: 1}
  - {position: [0, 0.25, 0], spin: -1}
