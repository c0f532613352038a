# The NMPC pick-and-place (sim_pick_and_place.yaml) split into two processes over DDS (docs/dds.md):
#   ground: planner (nmpc) + mission;   air: plant, estimator, controllers, arm, failsafe.
# link_failsafe sits between the ground's references and the controllers; on a lost link (no
# heartbeat for deploy.failsafe.timeout_s) it holds a hover on board until `osprey mission resume`.
#   osprey run configs/graphs/sim_pick_and_place_split.yaml --process air --out out/air &
#   osprey run configs/graphs/sim_pick_and_place_split.yaml --process ground --out out/ground
# Domain and vehicle id from the environment (tests run several deployments at once).
osprey: 1
name: sim_pick_and_place_split
include:
  - file: sim_pick_and_place.yaml
nodes:
  - name: failsafe
    plugin: link_failsafe
    rate: 250
    params:
      model: ../models/quadrotor_arm.yaml
connections:
  - {from: planner.reference, to: failsafe.ground_reference, depth: 8}
  - {from: failsafe.reference, to: controller.reference, replace: true}
  - {from: failsafe.reference, to: arm.reference, replace: true}
  - {from: estimator.state, to: failsafe.state}
  - {from: failsafe.status, to: mission.vehicle}
  - {from: mission.vehicle_command, to: failsafe.command, depth: 8}
summary:
  failsafe_holds: failsafe.holds
  failsafe_resumes: failsafe.resumes
  mission_resumes: mission.resumes
  object_held: plant.object_held
  object_distance_to_place: plant.object_distance_to_place
deploy:
  domain: ${OSPREY_DEPLOY_DOMAIN:-0}
  vehicle_id: ${OSPREY_VEHICLE_ID:-uav1}
  clock: air            # the ground adopts the vehicle's clock: a reference's start means the same on both
  # node: the vehicle's hold; link_inputs: the ground's mission pauses when it loses the vehicle.
  failsafe: {timeout_s: 0.5, action: hold, node: failsafe, command: mission.command, link_inputs: [mission.link]}
  processes:
    ground: [planner, mission]
    air: [plant, estimator, controller, arm, failsafe]
