# expect: horizon_type.yaml:4:10: 'horizon' must be an integer in [1, 100000], got "fifty"
osprey_problem: 1
model: {plugin: quadrotor_arm, params: {model: ../../../configs/models/quadrotor_arm.yaml}}
horizon: fifty
duration: 3.0
costs: [{type: tilt, max_tilt_deg: 30, weight: 1}]
