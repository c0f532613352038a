# expect: 'hover': no controls hold this state at rest
# expect: hover_tilted.yaml:10:29:
osprey_problem: 1
model: {plugin: quadrotor_arm, params: {model: ../../../configs/models/quadrotor_arm.yaml}}
horizon: 50
duration: 3.0
initial_state:
  quaternion: [0.9, 0.3, 0, 0]
costs:
  - {type: control, target: hover, weights: 1}
