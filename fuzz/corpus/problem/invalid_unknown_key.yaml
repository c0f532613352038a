# expect: unknown_key.yaml:5:1: unknown key 'horizn' in the problem (did you mean 'horizon'?)
osprey_problem: 1
model: {plugin: quadrotor_arm, params: {model: ../../../configs/models/quadrotor_arm.yaml}}
duration: 3.0
horizn: 50
costs: [{type: tilt, max_tilt_deg: 30, weight: 1}]
