# The pick-and-place mission on an ideal manipulator (plugins/mock/mock_manipulator: it follows
# the reference exactly): the mission and planner logic without physics. The planner is the
# manual baseline here (tests/graphs/mission/mock_pick_and_place_nmpc.yaml: the NMPC); tests
# inject faults with --set (plant.never_hold=true, plant.drop_at_s=12, ...).
osprey: 1
name: mock_pick_and_place
seed: 1
duration: 60.0
nodes:
  - name: plant
    plugin: mock_manipulator
    rate: 100
    params:
      model: ../models/quadrotor_arm.yaml
      initial_position: [-1.5, 0.0, 1.0]
      initial_joints: [1.309, 0.0]
      object_position: [0.0, 0.0, 0.9]
  - name: planner
    plugin: manual_reference
    rate: 50
    params:
      model: ../models/quadrotor_arm.yaml
  - name: mission
    plugin: pick_and_place
    rate: 50
    params:
      model: ../models/quadrotor_arm.yaml
      cruise_height: 1.0
      place_position: [0.0, 1.0, 0.9]
      land_position: [-1.0, 1.0, 0.6]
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
  - {from: plant.state, to: planner.state}
  - {from: plant.state, to: mission.state}
  - {from: plant.object, to: mission.object}
  - {from: plant.gripper, to: mission.gripper}
  - {from: planner.reference, to: plant.reference}
  - {from: planner.status, to: mission.planner}
  - {from: mission.goal, to: planner.goal}
  - {from: mission.gripper_command, to: plant.gripper_command}
record: all
