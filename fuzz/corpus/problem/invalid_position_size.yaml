# expect: position_size.yaml:7:13: initial_state.position must have 3 numbers (x y z), got 2
osprey_problem: 1
model: {plugin: quadrotor_arm, params: {model: ../../../configs/models/quadrotor_arm.yaml}}
horizon: 50
duration: 3.0
initial_state:
  position: [1.0, 2.0]
costs: [{type: tilt, max_tilt_deg: 30, weight: 1}]
