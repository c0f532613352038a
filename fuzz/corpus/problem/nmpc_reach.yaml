# The NMPC's problem template (plugins/nmpc): bring the gripper tip (or, for a base goal, the base
# link) to a target in `duration` seconds and arrive at rest, level. The nmpc component sets, per
# goal: duration, initial_state (the estimated pose and joints), costs.reach.target, and for base
# goals costs.reach.type = frame_position with frame = base_link. The rest is grasp.yaml's
# formulation (docs/problems.md): velocity-only running costs, effort near hover, soft limits.
osprey_problem: 1
name: nmpc_reach
description: reach a tip or base target in a given time, at rest

model:
  plugin: quadrotor_arm
  params: {model: ../models/quadrotor_arm.yaml}
tip_frame: gripper_tip

horizon: 50
duration: 3.0

initial_state:
  position: [-1.5, 0.0, 1.0]
  quaternion: [1, 0, 0, 0]
  joints: neutral

costs:
  - name: velocity
    type: state
    stages: running
    weight_unit: per_second
    weights: {angular_velocity: 1.0, linear_velocity: 1.0, joint_velocities: 0.1}
  - name: effort
    type: control
    target: hover
    weight_unit: per_second
    weights: {rotors: 1.0e-10, joint_torques: 0.5}
  - name: reach
    type: tip_position
    stages: terminal
    target: [0.0, 0.0, 0.9]
    weights: 1000.0
  # Arrive at rest and level: a hover the tracking controller can hold after the reference ends.
  # Heading is free (the arm reaches in the body's x-z plane: the vehicle turns to the target).
  - name: arrive
    type: state
    stages: terminal
    weights: {angular_velocity: 100.0, linear_velocity: 100.0, joint_velocities: 10.0}
  - name: level
    type: tilt
    stages: terminal
    max_tilt_deg: 0
    weight: 1.0e6
  - name: joint_limits
    type: joint_limits
    lower: [1.309, -1.5707963267948966]
    upper: [2.880, 3.141592653589793]
    margin: 0.02
    weight_unit: per_second
    weight: 10000.0
  - name: ground
    type: ground_clearance
    frames: [base_link, link_1, link_2, gripper_tip]
    height: 0.3
    weight_unit: per_second
    weight: 10000.0
  # The base stays above the target (the nmpc component sets the height per goal: target z +
  # base_above_target_m), so the arm reaches down to the object and never under the stand's top.
  - name: above_target
    type: ground_clearance
    frames: [base_link]
    height: 0.95
    weight_unit: per_second
    weight: 10000.0
  - name: tilt
    type: tilt
    max_tilt_deg: 25
    weight_unit: per_second
    weight: 10000.0

u_guess: hover
solver: {plugin: stagewise_newton}
budget: {max_iterations: 100}
