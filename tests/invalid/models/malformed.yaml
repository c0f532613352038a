urdf: ../../../configs/models/quadrotor.urdf
base_link: base_link
rotors: [ {position: [0.25, 0, 0], spin: 1
tip_link: base_link
# expect: malformed.yaml:
# expect: YAML syntax error
