# Issue 7 in the loop: pick_sweep_no_wind.yaml's 50 draws (start pose, object position on its stand,
# 10% mass mismatch, centre-of-mass offset, rotor noise, sensor noise; no gusts), the NMPC
# pick-and-place with the object's pose from ground truth (nmpc) and from the on-board camera
# (nmpc_vision: camera_synthetic -> led_markers, sim_pick_and_place_vision.yaml). docs/vision.md.
#   osprey scenario configs/scenarios/pick_sweep_vision.yaml --parallel 2
osprey_scenario: 1
name: pick_sweep_vision
runs: 50
seed: 1000
variants:
  - {name: nmpc, graph: ../graphs/sim_pick_and_place.yaml}
  - {name: nmpc_vision, graph: ../graphs/sim_pick_and_place_vision.yaml}
randomize:
  plant.initial_position: {uniform: [[-2.0, -0.6, 0.9], [-1.2, 0.6, 1.2]]}
  plant.stand_position: {uniform: [[-0.1, -0.1, 0.82], [0.1, 0.1, 0.92]]}
  plant.mass_scale: {uniform: [0.9, 1.1]}
  plant.base_com_offset: {uniform: [[-0.01, -0.01, -0.01], [0.01, 0.01, 0.01]]}
set:
  plant.wind_gust_std: 0.0
  plant.rotor_noise: 0.02
