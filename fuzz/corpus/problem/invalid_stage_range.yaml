# expect: stage_range.yaml:7:49: costs[0] ('tilt').stages[1] must be an integer in [0, 50], got 60
osprey_problem: 1
model: {plugin: quadrotor_arm, params: {model: ../../../configs/models/quadrotor_arm.yaml}}
horizon: 50
duration: 3.0
costs:
  - {type: tilt, max_tilt_deg: 30, stages: [10, 60], weight: 1}
