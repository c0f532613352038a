# expect: negative_weight.yaml:8:25: costs[0] ('tip_position').weights must be >= 0, got -1.0
osprey_problem: 1
model: {plugin: quadrotor_arm, params: {model: ../../../configs/models/quadrotor_arm.yaml}}
horizon: 50
duration: 3.0
costs:
  - type: tip_position
    weights: [1.0, 1.0, -1.0]
    target: [0, 0, 1]
