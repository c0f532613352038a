# A small nonlinear problem: from a hover, move the base 0.4 m forward and 0.2 m up in 1.2 s and
# stop there, on the full multibody dynamics of the quadrotor with a 2-DoF arm. Short enough to
# solve in well under a second; the solver conformance suite (docs/solvers.md) uses it as its
# nonlinear check. Format: docs/problems.md.
#
# The arm hangs down (joint 1 near its upper limit): a stable pendulum. The neutral configuration
# (arm forward and up) is an unstable equilibrium whose shooting sensitivities grow like exp(8.5 t).
osprey_problem: 1
name: hover_step
description: hover at (0, 0, 1), arrive at rest at (0.4, 0, 1.2) after 1.2 s, arm hanging

model:
  plugin: quadrotor_arm
  params: {model: ../models/quadrotor_arm.yaml}
tip_frame: gripper_tip

horizon: 20          # N; dt = 0.06 s
duration: 1.2        # [s]

initial_state:
  position: [0.0, 0.0, 1.0]
  quaternion: [1, 0, 0, 0]
  joints: [2.8, 0.0]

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
  - name: arrive
    type: state
    stages: terminal
    target: {position: [0.4, 0.0, 1.2], joints: [2.8, 0.0]}
    weights: {orientation: 10.0, position: 100.0, joints: 1.0,
              angular_velocity: 10.0, linear_velocity: 10.0, joint_velocities: 1.0}

u_guess: hover
solver: {plugin: stagewise_newton}
budget: {max_iterations: 100, max_time_s: 60}
