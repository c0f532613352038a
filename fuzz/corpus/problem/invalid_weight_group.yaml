# expect: weight_group.yaml:9:15: unknown key 'linear_velocty' in costs[0] ('velocity').weights (did you mean 'linear_velocity'?)
osprey_problem: 1
model: {plugin: quadrotor_arm, params: {model: ../../../configs/models/quadrotor_arm.yaml}}
horizon: 50
duration: 3.0
costs:
  - type: state
    name: velocity
    weights: {linear_velocty: 1.0}
