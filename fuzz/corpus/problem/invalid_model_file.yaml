# expect: model_file.yaml:3:48: parameter 'model' of plugin 'quadrotor_arm': file
osprey_problem: 1
model: {plugin: quadrotor_arm, params: {model: no_such_model.yaml}}
horizon: 50
duration: 3.0
costs: [{type: tilt, max_tilt_deg: 30, weight: 1}]
