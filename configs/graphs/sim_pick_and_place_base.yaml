# Everything of the simulated pick-and-place except the planner (included by
# sim_pick_and_place.yaml: NMPC, and sim_pick_and_place_manual.yaml: the manual baseline).
#   MuJoCo plant (500 Hz node, 1 kHz physics) -> mocap 120 Hz + IMU -> mocap_ekf (250 Hz)
#   -> planner (reference) -> feedback_linearization (rotors, 250 Hz) + joint_pid (servos, 250 Hz)
#   mission (50 Hz): take off, approach, grasp, retrieve, place, release, land.
# The object, a bottle-sized box (5 x 5 x 16 cm, 0.1 kg), stands on a stand whose top is at
# (0, 0, 0.87); it is grasped at its centre, 8 cm above the stand top (at its 3 cm a gripper tip
# undershooting by 2 cm would hit the stand). The drop-off pad's top is at (1.2, 0, 0.87).
osprey: 1
name: sim_pick_and_place_base
seed: 1
duration: 40.0
nodes:
  - name: plant
    plugin: sim_mujoco
    rate: 500
    params:
      model: ../models/quadrotor_arm.yaml
      timestep: 0.001
      initial_position: [-1.5, 0.0, 1.0]
      start_in_hover: true
      stand_position: [0.0, 0.0, 0.87]
      place_position: [1.2, 0.0, 0.87]
      object_mass: 0.1
      object_size: [0.05, 0.05, 0.16]
  - name: estimator
    plugin: mocap_ekf
    rate: 250
    params:
      model: ../models/quadrotor_arm.yaml
  - name: controller
    plugin: feedback_linearization
    rate: 250
    params:
      model: ../models/quadrotor_arm.yaml
      # Stiffer than the defaults (2.5 rad/s): gusts of 0.3 N would push the tip out of the 1.5 cm
      # grasp tolerance. 4 rad/s, critically damped, stays well inside the attitude loop (12 rad/s).
      kp_position: [16.0, 16.0, 16.0]
      kd_velocity: [8.0, 8.0, 8.0]
      ki_position: [2.0, 2.0, 6.0]   # model mismatch (mass, centre of mass) and wind are not in the model
      integral_limit: [4.0, 4.0, 4.0]
  - name: arm
    plugin: joint_pid
    rate: 250
    params:
      model: ../models/quadrotor_arm.yaml
      output: position
  - name: mission
    plugin: pick_and_place
    rate: 50
    params:
      model: ../models/quadrotor_arm.yaml
      cruise_height: 1.0
      approach_duration_s: 2.6       # planned approach: the tip at the grasp point 2.6 s after it starts
      grasp_tolerance_m: 0.015       # inside the gripper's own 2 cm (plant.grasp_tolerance)
      phase_timeout_s: 30.0
      place_position: [1.2, 0.0, 0.95]   # the object's centre resting on the pad
      # Beside the pad, not in front of it: the extended arm (tip 0.5 m ahead of the base) must not
      # come down on the pad while the base descends.
      land_position: [0.6, -0.8, 0.6]
summary:
  success: mission.success
  grasped: mission.grasped
  time_to_grasp_s: mission.time_to_grasp_s
  tip_error_at_grasp_m: mission.tip_error_at_grasp_m
  placed: mission.placed
  placement_error_m: mission.placement_error_m
  max_tilt_deg: mission.max_tilt_deg
  abort_reason: mission.abort_reason
  aborted_in: mission.aborted_in
connections:
  - {from: plant.mocap_pose, to: estimator.mocap}
  - {from: plant.imu, to: estimator.imu, depth: 4}   # 1 kHz IMU into a 250 Hz estimator
  - {from: plant.imu, to: controller.imu, depth: 4}  # the controller's inertial descent when the state is lost
  - {from: plant.joint_state, to: estimator.joints}
  - {from: plant.joint_state, to: arm.joints}
  - {from: estimator.state, to: controller.state}
  - {from: estimator.state, to: mission.state}
  - {from: controller.rotors, to: plant.rotor_command}
  - {from: arm.command, to: plant.joint_command}
  - {from: plant.object_pose, to: mission.object}
  - {from: plant.gripper_state, to: mission.gripper}
  - {from: mission.gripper_command, to: plant.gripper_command}
record: all
