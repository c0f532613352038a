# expect: joint_limits_size.yaml:8:12: costs[0] ('joint_limits').lower must have 2 numbers, got 1
osprey_problem: 1
model: {plugin: quadrotor_arm, params: {model: ../../../configs/models/quadrotor_arm.yaml}}
horizon: 50
duration: 3.0
costs:
  - type: joint_limits
    lower: [0.0]
    upper: [1.0, 1.0]
    weight: 1
