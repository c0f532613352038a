# A problem file that selects the third-party solver, exactly like the built-in ones:
#   OSPREY_PLUGIN_PATH=<build dir of this example> osprey solve examples/third_party_solver/problem.yaml
# (`osprey solve ANY_PROBLEM.yaml --solver tp_ilqr` selects it for any other problem file.)
# The model file comes from osprey's configs: the source tree's by default, an installed SDK's
# with OSPREY_CONFIGS=<prefix>/share/osprey/configs.
osprey_problem: 1
name: tp_ilqr_sidestep
description: hover at (0, 0, 1), arrive at rest 0.3 m to the left and 0.1 m lower after 1.5 s, arm hanging

model:
  plugin: quadrotor_arm
  params: {model: "${OSPREY_CONFIGS:-../../configs}/models/quadrotor_arm.yaml"}
tip_frame: gripper_tip

horizon: 25
duration: 1.5

initial_state:
  position: [0.0, 0.0, 1.0]
  joints: [2.8, 0.0]          # the arm hanging down (stable)

costs:
  - {name: velocity, type: state, stages: running, weight_unit: per_second,
     weights: {angular_velocity: 1.0, linear_velocity: 1.0, joint_velocities: 0.1}}
  - {name: effort, type: control, target: hover, weight_unit: per_second,
     weights: {rotors: 1.0e-10, joint_torques: 0.5}}
  - {name: arrive, type: state, stages: terminal,
     target: {position: [0.0, 0.3, 0.9], joints: [2.8, 0.0]},
     weights: {orientation: 10.0, position: 100.0, joints: 1.0,
               angular_velocity: 10.0, linear_velocity: 10.0, joint_velocities: 1.0}}

u_guess: hover
solver:
  plugin: tp_ilqr
  params: {cost_tolerance: 1.0e-10, max_line_search_steps: 12}
budget: {max_iterations: 100, max_time_s: 10}
