# The paper's comparison: the same simulated pick-and-place with the manual baseline
# (manual_reference: fly to a pre-grasp point, extend the arm, close in, one after the other).
osprey: 1
name: sim_pick_and_place_manual
# Longer than the base graph's 40 s: a scripted approach that misses replays its close-in segments.
duration: 60.0
include:
  - file: sim_pick_and_place_base.yaml
nodes:
  - name: planner
    plugin: manual_reference
    rate: 50
    params:
      model: ../models/quadrotor_arm.yaml
connections:
  - {from: estimator.state, to: planner.state}
  - {from: planner.reference, to: controller.reference}
  - {from: planner.reference, to: arm.reference}
  - {from: planner.status, to: mission.planner}
  - {from: mission.goal, to: planner.goal}
