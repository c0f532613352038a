# osprey solve on a problem whose model is invalid: a clear message and exit code 2 (this crashed
# with SIGSEGV: the exception's code was unloaded with the plugin before main printed it).
# expect: model_zero_mass.yaml:6:48: 
# expect: zero_mass.yaml: the robot has zero total mass
osprey_problem: 1
model: {plugin: quadrotor_arm, params: {model: ../../data/models/zero_mass.yaml}}
horizon: 50
duration: 3.0
costs: [{type: tilt, max_tilt_deg: 30, weight: 1}]
