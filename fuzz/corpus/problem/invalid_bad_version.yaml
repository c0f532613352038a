# expect: bad_version.yaml:2:17: unsupported problem format version 2; expected 'osprey_problem: 1'
osprey_problem: 2
model: {plugin: quadrotor_arm, params: {model: ../../../configs/models/quadrotor_arm.yaml}}
horizon: 50
duration: 3.0
costs: [{type: tilt, max_tilt_deg: 30, weight: 1}]
