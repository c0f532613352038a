# expect: duration_and_dt.yaml:6:5: give either 'duration' (dt = duration / horizon) or 'dt', not both
osprey_problem: 1
model: {plugin: quadrotor_arm, params: {model: ../../../configs/models/quadrotor_arm.yaml}}
horizon: 50
duration: 3.0
dt: 0.06
costs: [{type: tilt, max_tilt_deg: 30, weight: 1}]
