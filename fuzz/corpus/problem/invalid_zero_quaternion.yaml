# expect: zero_quaternion.yaml:7:15: initial_state.quaternion (w x y z) is zero
osprey_problem: 1
model: {plugin: quadrotor_arm, params: {model: ../../../configs/models/quadrotor_arm.yaml}}
horizon: 50
duration: 3.0
initial_state:
  quaternion: [0, 0, 0, 0]
costs: [{type: tilt, max_tilt_deg: 30, weight: 1}]
