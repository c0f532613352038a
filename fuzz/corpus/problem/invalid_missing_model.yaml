# expect: the problem is missing required key 'model'
# expect: missing_model.yaml:3:1:
osprey_problem: 1
horizon: 50
duration: 3.0
costs: [{type: tilt, max_tilt_deg: 30, weight: 1}]
