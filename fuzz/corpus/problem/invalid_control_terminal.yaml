# expect: costs[0] ('control'): a control cost needs a stage before the terminal stage N = 50
# expect: control_terminal.yaml:8:5:
osprey_problem: 1
model: {plugin: quadrotor_arm, params: {model: ../../../configs/models/quadrotor_arm.yaml}}
horizon: 50
duration: 3.0
costs:
  - {type: control, stages: terminal, weights: 1}
