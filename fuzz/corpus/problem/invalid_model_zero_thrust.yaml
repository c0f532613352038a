# osprey solve on a model with k_t = 0 (crashed with SIGSEGV).
# expect: model_zero_thrust.yaml:5:48: 
# expect: zero_thrust.yaml:5:35: 'thrust_constant' must be > 0, got 0
osprey_problem: 1
model: {plugin: quadrotor_arm, params: {model: ../../data/models/zero_thrust.yaml}}
horizon: 50
duration: 3.0
costs: [{type: tilt, max_tilt_deg: 30, weight: 1}]
