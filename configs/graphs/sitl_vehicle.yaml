# The vehicle side of software-in-the-loop with PX4's MAVLink (issue 14): the MuJoCo plant of the
# pick-and-place scene (object on its stand, drop-off pad) behind the PX4 autopilot emulator, the
# arm's Dynamixel bus emulator (a pty linked at $OSPREY_SITL_DIR/servos, default /tmp/osprey-sitl)
# and a NatNet server emulator streaming the vehicle and the object (udp 127.0.0.1:$OSPREY_NATNET_PORT),
# which answers on udp://127.0.0.1:14580 and sends to 127.0.0.1:14540 (PX4 SITL's offboard
# ports), as a flight controller would: the companion's flight graph runs the px4 driver against
# it exactly as against the real vehicle.
#   osprey run configs/graphs/sitl_vehicle.yaml --real-time
# The vehicle starts disarmed on the ground (it rests on the arm's shoulder and a rotor disc,
# slightly tilted: docs/reliability.md), in AUTO.LOITER. Stream SET_ATTITUDE_TARGET for more than
# a second, switch to OFFBOARD, arm. plugins/px4_emulator/README.md has the behaviour.
osprey: 1
name: sitl_vehicle
seed: 1
duration: 3600.0
nodes:
  - name: plant
    plugin: sim_mujoco
    rate: 500
    params:
      model: ../models/quadrotor_arm.yaml
      timestep: 0.001
      initial_position: [-1.5, 0.0, 0.12]
      stand_position: [0.0, 0.0, 0.87]
      place_position: [1.2, 0.0, 0.87]
      object_mass: 0.1
      object_size: [0.05, 0.05, 0.16]
  - name: servo_bus
    plugin: dynamixel_emulator
    rate: 1000
    params:
      model: ../models/quadrotor_arm.yaml
      # A pseudo-terminal, with a stable name for the flight graph's driver (serial://LINK:1000000).
      device_link: ${OSPREY_SITL_DIR:-/tmp/osprey-sitl}/servos
      servos:   # as the flight graph's arm_servos
        shoulder: {id: 1, model: xm430-w350, joint: joint_1, zero_offset: 2.0}
        elbow:    {id: 2, model: xm430-w350, joint: joint_2, direction: -1, zero_offset: 0.5}
        gripper:  {id: 3, model: xm430-w350, joint: gripper, open: 0.6, closed: -0.3, grip_current: 0.5}
  - name: mocap_server
    plugin: natnet_emulator
    rate: 500
    params:
      port: ${OSPREY_NATNET_PORT:-1510}   # Motive's command port, on 127.0.0.1
      version: "4.1"
      up_axis: y
      rate: 120.0
      latency: 0.005
  - name: autopilot
    plugin: px4_emulator
    rate: 500
    params:
      model: ../models/quadrotor_arm.yaml
      url: udp://127.0.0.1:14580?remote=127.0.0.1:14540
      offboard_loss_timeout: 1.0      # COM_OF_LOSS_T
      offboard_loss_action: hold      # COM_OBL_RC_ACT: hold | land
summary:
  final_mode: autopilot.final_mode
  armed: autopilot.armed
  landed_state: autopilot.landed_state
  failsafes: autopilot.failsafes
  setpoints: autopilot.setpoints
  final_position: plant.final_position
connections:
  - {from: plant.truth_state, to: autopilot.truth_state}
  - {from: plant.imu, to: autopilot.imu, depth: 4}
  - {from: autopilot.rotor_command, to: plant.rotor_command}
  - {from: plant.joint_state, to: servo_bus.joint_state}
  - {from: plant.gripper_state, to: servo_bus.gripper_state}
  - {from: servo_bus.joint_command, to: plant.joint_command}
  - {from: servo_bus.gripper_command, to: plant.gripper_command}
  - {from: plant.mocap_pose, to: mocap_server.mocap_pose}
  - {from: plant.object_pose, to: mocap_server.object_pose}
record: all
