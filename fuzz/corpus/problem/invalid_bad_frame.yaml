# expect: bad_frame.yaml:6:12: 'tip_frame': the model has no frame 'gripper_tp' (did you mean 'gripper_tip'?)
osprey_problem: 1
model: {plugin: quadrotor_arm, params: {model: ../../../configs/models/quadrotor_arm.yaml}}
horizon: 50
duration: 3.0
tip_frame: gripper_tp
costs: [{type: tilt, max_tilt_deg: 30, weight: 1}]
