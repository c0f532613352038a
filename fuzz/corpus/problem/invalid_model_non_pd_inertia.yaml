# osprey solve on a model with a non-positive-definite inertia (crashed with SIGSEGV).
# expect: model_non_pd_inertia.yaml:5:48: 
# expect: link 'bad_link': rotational inertia must be symmetric positive definite
osprey_problem: 1
model: {plugin: quadrotor_arm, params: {model: ../../data/models/non_pd_inertia.yaml}}
horizon: 50
duration: 3.0
costs: [{type: tilt, max_tilt_deg: 30, weight: 1}]
