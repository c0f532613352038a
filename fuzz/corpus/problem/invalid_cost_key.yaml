# expect: cost_key.yaml:8:5: unknown key 'max_tilt_degrees' in costs[0] (type tilt) (did you mean 'max_tilt_deg'?)
osprey_problem: 1
model: {plugin: quadrotor_arm, params: {model: ../../../configs/models/quadrotor_arm.yaml}}
horizon: 50
duration: 3.0
costs:
  - type: tilt
    max_tilt_degrees: 30
    weight: 1
