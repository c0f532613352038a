# The project's main job (issue 5): closed-loop aerial pick-and-place in simulation with NMPC
# references (receding horizon on the full multibody dynamics, Stagewise Newton), faster than real
# time in sim time. README's first command runs it and plots the result:
#   osprey run configs/graphs/sim_pick_and_place.yaml --out out/sim_pick_and_place
osprey: 1
name: sim_pick_and_place
include:
  - file: sim_pick_and_place_base.yaml
    # Attitude integral: a centre-of-mass offset the NMPC's model does not have. (The manual
    # baseline's large scripted tilts wind it up: it runs without.) 300 on roll and pitch set up
    # a 1.5 Hz limit cycle on a 10 % lighter vehicle with the stiffer position loop (sweep run 9).
    set: {controller.ki_attitude: [100.0, 100.0, 20.0]}
nodes:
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
      payload_mass: 0.1       # the object (plant.object_mass)
summary:
  nmpc_rate_hz: planner.rate_hz
  nmpc_solve_ms_p50: planner.solve_ms_p50
  nmpc_solve_ms_max: planner.solve_ms_max
  nmpc_failures: planner.failures
connections:
  - {from: estimator.state, to: planner.state}
  - {from: planner.reference, to: controller.reference}
  - {from: planner.reference, to: arm.reference}
  - {from: planner.status, to: mission.planner}
  - {from: mission.goal, to: planner.goal}
