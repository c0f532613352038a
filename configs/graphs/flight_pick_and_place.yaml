# The flight graph of the pick-and-place (issue 14): what runs on the companion computer of the
# paper's vehicle. The PX4 autopilot flies attitude and thrust; osprey estimates the state, plans
# with the NMPC on the full multibody model, tracks the plan and sends SET_ATTITUDE_TARGET:
#   px4 (MAVLink) -> imu -> mocap_ekf -> nmpc -> feedback_linearization (attitude + thrust) -> px4
#   joint_pid -> the arm's servos;  pick_and_place: engage (OFFBOARD, arm), take off, approach,
#   grasp, retrieve, place, land with PX4's own landing.
# The arm's servos are Dynamixel XM430s on their bus (arm_servos: joint states, goals, the gripper,
# servo failures); the vehicle's and the object's poses come from OptiTrack's NatNet (mocap).
# Devices from the environment: OSPREY_PX4_URL (serial:///dev/ttyACM0:921600 on the vehicle,
# docs/px4.md), OSPREY_SERVOS_URL (the U2D2), OSPREY_NATNET_URL (Motive); software in the loop
# (configs/graphs/sitl_pick_and_place.yaml) points them at its emulators. The servo map must equal
# the emulator's (sitl_vehicle.yaml, servo_bus).
osprey: 1
name: flight_pick_and_place
seed: 1
duration: 120.0
nodes:
  - name: px4
    plugin: px4
    rate: 250
    params:
      # PX4 SITL's offboard link by default: the autopilot sends to this port, the driver answers.
      url: ${OSPREY_PX4_URL:-udp://127.0.0.1:14540}
      engage: command           # the mission engages the autopilot once its inputs are there
      rates: {HIGHRES_IMU: 250, ATTITUDE_QUATERNION: 50, LOCAL_POSITION_NED: 30}
      # Attitude only, no body-rate feed-forward: the receding-horizon NMPC starts every plan at the
      # measured state, so the reference's rate is the vehicle's own; fed forward to PX4's rate loop
      # it sustained a +-40 deg pitch oscillation in SITL.
      body_rates: false
  - name: arm_servos
    plugin: dynamixel
    rate: 250
    params:
      # The arm's Dynamixel bus (a U2D2): serial:///dev/serial/by-id/usb-FTDI_..._U2D2-if00-port0:1000000
      url: ${OSPREY_SERVOS_URL:-serial:///dev/ttyUSB0:1000000}
      model: ../models/quadrotor_arm.yaml
      servos:
        shoulder: {id: 1, model: xm430-w350, joint: joint_1, zero_offset: 2.0}
        elbow:    {id: 2, model: xm430-w350, joint: joint_2, direction: -1, zero_offset: 0.5}
        gripper:  {id: 3, model: xm430-w350, joint: gripper, open: 0.6, closed: -0.3, grip_current: 0.5}
  - name: mocap
    plugin: natnet
    rate: 250
    params:
      # Motive's command port (unicast): on the vehicle OSPREY_NATNET_URL=udp://<Motive's address>:1510
      server: ${OSPREY_NATNET_URL:-udp://127.0.0.1:1510}
      up_axis: y                # Motive's default streaming up axis
      bodies: {vehicle: vehicle, object: object}   # graph output -> Motive rigid body name
  - name: estimator
    plugin: mocap_ekf
    rate: 250
    params:
      model: ../models/quadrotor_arm.yaml
  - name: planner
    plugin: nmpc
    rate: 100                 # receding horizon replanning at 100 Hz
    params:
      problem: ../problems/nmpc_reach.yaml
      solver: {plugin: stagewise_newton}
      mode: receding
      first_iterations: 100
      replan_iterations: 1    # one warm-started Newton step per replan (real-time iteration)
      min_dt: 0.02
      payload_mass: 0.1       # the object
      # Lifting off, the vehicle bounces off the ground on its arm, which swings: from some of
      # those states no rollout is finite (SITL: 2 runs in 6). The plan in force carries on and
      # the next period replans; only 0.3 s of failed replans fail the goal.
      replan_failure_timeout_s: 0.3
  - name: controller
    plugin: feedback_linearization
    rate: 250
    params:
      model: ../models/quadrotor_arm.yaml
      publish_attitude_setpoint: true   # attitude, body rates and collective thrust for PX4
      kp_position: [16.0, 16.0, 16.0]
      kd_velocity: [8.0, 8.0, 8.0]
      ki_position: [2.0, 2.0, 6.0]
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
      takeoff_duration_s: 3.0        # from the ground
      approach_duration_s: 2.6
      grasp_tolerance_m: 0.015
      grasp_dwell_s: 0.3             # the tip settled, not passing through (PX4's attitude loop lags)
      phase_timeout_s: 30.0
      engage_timeout_s: 20.0
      place_position: [1.2, 0.0, 0.95]
      land_position: [0.6, -0.8, 0.6]   # then PX4's own landing (NAV_LAND) from there
summary:
  success: mission.success
  grasped: mission.grasped
  time_to_grasp_s: mission.time_to_grasp_s
  tip_error_at_grasp_m: mission.tip_error_at_grasp_m
  placed: mission.placed
  placement_error_m: mission.placement_error_m
  max_tilt_deg: mission.max_tilt_deg
  mission_time_s: mission.mission_time_s
  abort_reason: mission.abort_reason
  aborted_in: mission.aborted_in
  nmpc_rate_hz: planner.rate_hz
  nmpc_solve_ms_p50: planner.solve_ms_p50
  nmpc_solve_ms_max: planner.solve_ms_max
  autopilot_engage_state: px4.engage_state
  autopilot_setpoints_sent: px4.setpoints_sent
  autopilot_clock_offset_s: px4.clock_offset_s
  autopilot_link_losses: px4.link_losses
connections:
  - {from: px4.imu, to: estimator.imu, depth: 4}
  - {from: px4.imu, to: controller.imu, depth: 4}
  - {from: estimator.state, to: controller.state}
  - {from: estimator.state, to: mission.state}
  - {from: estimator.state, to: planner.state}
  - {from: planner.reference, to: controller.reference}
  - {from: planner.reference, to: arm.reference}
  - {from: planner.status, to: mission.planner}
  - {from: mission.goal, to: planner.goal}
  - {from: controller.attitude_setpoint, to: px4.attitude_setpoint}
  - {from: px4.autopilot, to: mission.autopilot}
  - {from: mission.autopilot_command, to: px4.command, depth: 4}
  - {from: arm_servos.joint_state, to: estimator.joints}
  - {from: arm_servos.joint_state, to: arm.joints}
  - {from: arm.command, to: arm_servos.joint_command}
  - {from: arm_servos.gripper_state, to: mission.gripper}
  - {from: mission.gripper_command, to: arm_servos.gripper_command, depth: 4}
  - {from: arm_servos.servo_status, to: mission.servos}
  - {from: mocap.vehicle, to: estimator.mocap, depth: 4}
  - {from: mocap.vehicle, to: px4.mocap_pose}
  - {from: mocap.object, to: mission.object}
record: all
