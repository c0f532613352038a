# expect: at_time_outside.yaml:8:14: costs[0] ('tip_position').at_time = 5.0 s is outside the horizon [0, 3.000000] s
osprey_problem: 1
model: {plugin: quadrotor_arm, params: {model: ../../../configs/models/quadrotor_arm.yaml}}
horizon: 50
duration: 3.0
costs:
  - type: tip_position
    at_time: 5.0
    target: [0, 0, 1]
    weights: 1
