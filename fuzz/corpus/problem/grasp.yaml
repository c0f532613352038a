# The paper's grasping task (§IV): from a hover 1.5 m away, bring the gripper tip to an object on a
# stand within 3 s (the paper plans over 2-5 s), on the full multibody dynamics of the quadrotor
# with a 2-DoF arm. Format: docs/problems.md.
#
# Scales (for solver tuning): the initial guess (hover held for 3 s) costs ~475, nearly all of it
# the tip 0.99 m from the object; a good solution costs well below 1. Rotor inputs are speeds
# squared (hover ~2.9e5 (rad/s)^2, bounds [0, 1.14e6]), so their weights are ~1e-10 and their
# Hessian entries ~1e-11: regularize relative to the diagonal, not by an absolute amount.
osprey_problem: 1
name: grasp
description: hover at 1.5 m, reach the object at (0, 0, 0.9) with the gripper tip in 3 s, stop there

model:
  plugin: quadrotor_arm
  params: {model: ../models/quadrotor_arm.yaml}
tip_frame: gripper_tip

horizon: 50          # N; dt = duration / N = 0.06 s
duration: 3.0        # [s]

initial_state:
  position: [-1.5, 0.0, 1.0]      # base link origin in the world [m]
  quaternion: [1, 0, 0, 0]        # level, facing +x (towards the object)
  joints: neutral                 # joint 1 at its lower limit (75 deg, arm forward), joint 2 straight
  # velocities: zero (hovering)

costs:
  # The paper's Q_k: velocities only, no pose tracking during the motion.
  - name: velocity
    type: state
    stages: running
    weight_unit: per_second
    weights: {angular_velocity: 1.0, linear_velocity: 1.0, joint_velocities: 0.1}

  # R_k: stay near the hover controls (rotor speeds squared ~3e5, joint torques ~0.5 N m).
  - name: effort
    type: control
    target: hover
    weight_unit: per_second
    weights: {rotors: 1.0e-10, joint_torques: 0.5}

  # The grasp: the gripper tip at the object at the end of the horizon (t = 3 s).
  - name: grasp
    type: tip_position
    at_time: 3.0
    target: [0.0, 0.0, 0.9]
    weights: 1000.0

  # Arrive at rest and level, ready to close the gripper.
  - name: arrive
    type: state
    stages: terminal
    weights: {orientation: 10.0, angular_velocity: 10.0, linear_velocity: 10.0, joint_velocities: 1.0}

  # Soft constraints.
  - name: joint_limits
    type: joint_limits
    lower: [1.309, -1.5707963267948966]     # the URDF's limits [rad]
    upper: [2.880, 3.141592653589793]
    margin: 0.0
    weight_unit: per_second
    weight: 10000.0
  - name: ground
    type: ground_clearance
    frames: [base_link, link_1, link_2, gripper_tip]
    height: 0.3                              # [m] above the ground (the object stands at 0.9 m)
    weight_unit: per_second
    weight: 10000.0
  - name: tilt
    type: tilt
    max_tilt_deg: 30
    weight_unit: per_second
    weight: 10000.0

u_guess: hover
solver: {plugin: stagewise_newton}
budget: {max_iterations: 200, max_time_s: 60}
