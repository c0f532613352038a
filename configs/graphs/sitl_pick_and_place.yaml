# Software in the loop (issue 14): the flight graph (flight_pick_and_place.yaml) against the
# simulated vehicle (sitl_vehicle.yaml: the MuJoCo plant behind the PX4 autopilot emulator), two
# processes in real time on loopback. The autopilot link is MAVLink over UDP between the px4
# driver and the emulator, exactly as with a real PX4; the arm's servos and the gripper are
# Dynamixel Protocol 2.0 between the dynamixel driver and the servo-bus emulator on a pty (linked
# at $OSPREY_SITL_DIR/servos); the vehicle's and the object's poses are NatNet 4.1 between the
# natnet driver and the NatNet server emulator. DDS carries only the heartbeats and the clock:
#   osprey run configs/graphs/sitl_pick_and_place.yaml --process vehicle --out out/sitl/vehicle &
#   osprey run configs/graphs/sitl_pick_and_place.yaml --process flight --out out/sitl/flight
# (`scripts/osprey-dev sitl` runs both and prints the summaries.) The vehicle's process ends when
# the vehicle has landed and disarmed; killed mid-flight, the flight leaves PX4's offboard failsafe
# holding the vehicle (AUTO.LOITER). Ports and DDS domain from the environment, so that tests can
# run beside each other: OSPREY_PX4_URL (the driver's), OSPREY_PX4_EMULATOR_URL (the emulator's),
# OSPREY_NATNET_PORT, OSPREY_SITL_DIR, OSPREY_DEPLOY_DOMAIN, OSPREY_VEHICLE_ID.
osprey: 1
name: sitl_pick_and_place
duration: 120.0
include:
  - file: sitl_vehicle.yaml
    set:
      autopilot.url: ${OSPREY_PX4_EMULATOR_URL:-udp://127.0.0.1:14580?remote=127.0.0.1:14540}
      autopilot.stop_when_landed: true
  - file: flight_pick_and_place.yaml
    set:
      arm_servos.url: serial://${OSPREY_SITL_DIR:-/tmp/osprey-sitl}/servos:1000000
      mocap.server: udp://127.0.0.1:${OSPREY_NATNET_PORT:-1510}
summary:
  final_mode: autopilot.final_mode
  armed: autopilot.armed
  landed_state: autopilot.landed_state
  failsafes: autopilot.failsafes
  setpoints: autopilot.setpoints
  final_position: plant.final_position
  object_held: plant.object_held
  object_distance_to_place: plant.object_distance_to_place
deploy:
  domain: ${OSPREY_DEPLOY_DOMAIN:-0}
  vehicle_id: ${OSPREY_VEHICLE_ID:-uav1}
  clock: vehicle       # the flight adopts the simulated vehicle's clock (mocap stamps)
  processes:
    vehicle: [plant, autopilot, servo_bus, mocap_server]
    flight: [px4, arm_servos, mocap, estimator, planner, controller, arm, mission]
