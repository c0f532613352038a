# The pick-and-place mission on an ideal manipulator (mock_manipulator follows the reference
# exactly) with the NMPC as the planner: mission, planner and solver logic without physics.
# Tests inject faults with --set (plant.never_hold=true, planner.solver.plugin=mock_solver, ...).
osprey: 1
name: mock_pick_and_place_nmpc
seed: 1
duration: 60.0
nodes:
  - name: plant
    plugin: mock_manipulator
    rate: 100
    params:
      model: ../../../configs/models/quadrotor_arm.yaml
      initial_position: [-1.5, 0.0, 1.0]
      initial_joints: [1.309, 0.0]
      object_position: [0.0, 0.0, 0.9]
  - name: planner
    plugin: nmpc
    rate: 20
    params:
      problem: ../../../configs/problems/nmpc_reach.yaml
      mode: receding
      replan_iterations: 2
  - name: mission
    plugin: pick_and_place
    rate: 50
    params:
      model: ../../../configs/models/quadrotor_arm.yaml
      cruise_height: 1.0
      place_position: [0.0, 1.0, 0.9]
      land_position: [-1.0, 1.0, 0.6]
summary:
  success: mission.success
  grasped: mission.grasped
  time_to_grasp_s: mission.time_to_grasp_s
  placed: mission.placed
  placement_error_m: mission.placement_error_m
  max_tilt_deg: mission.max_tilt_deg
  abort_reason: mission.abort_reason
  aborted_in: mission.aborted_in
  nmpc_solves: planner.solves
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
