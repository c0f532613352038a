# expect: a problem file must start with 'osprey_problem: 1'
# expect: no_version.yaml:3:1:
name: no_version
model: {plugin: quadrotor_arm, params: {model: ../../../configs/models/quadrotor_arm.yaml}}
horizon: 50
duration: 3.0
costs: [{type: tilt, max_tilt_deg: 30, weight: 1}]
