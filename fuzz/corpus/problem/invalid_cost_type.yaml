# expect: cost_type.yaml:7:11: costs[0].type 'tip_positon' is not a cost type (did you mean 'tip_position'?)
osprey_problem: 1
model: {plugin: quadrotor_arm, params: {model: ../../../configs/models/quadrotor_arm.yaml}}
horizon: 50
duration: 3.0
costs:
  - type: tip_positon
    target: [0, 0, 1]
    weights: 1
