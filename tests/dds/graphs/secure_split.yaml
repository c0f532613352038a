# The NMPC pick-and-place split (configs/graphs/sim_pick_and_place_split.yaml) under DDS Security
# (docs/security.md): its deploy section again, with `security`. The files come from
# `scripts/osprey-dev certs` in the test's temp dir (tests/integration/dds_mission_split_test.cpp).
osprey: 1
name: sim_pick_and_place_split_secure
include:
  - file: ../../../configs/graphs/sim_pick_and_place_split.yaml
deploy:
  domain: ${OSPREY_DEPLOY_DOMAIN:-0}
  vehicle_id: ${OSPREY_VEHICLE_ID:-uav1}
  clock: air
  failsafe: {timeout_s: 0.5, action: hold, node: failsafe, command: mission.command, link_inputs: [mission.link]}
  security: {dir: "${OSPREY_SECURITY_DIR:-certs}", protection: encrypt}
  processes:
    ground: [planner, mission]
    air: [plant, estimator, controller, arm, failsafe]
