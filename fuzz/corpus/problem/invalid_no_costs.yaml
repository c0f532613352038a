# expect: no_costs.yaml:6:8: 'costs' must be a non-empty list
osprey_problem: 1
model: {plugin: quadrotor_arm, params: {model: ../../../configs/models/quadrotor_arm.yaml}}
horizon: 50
duration: 3.0
costs: []
