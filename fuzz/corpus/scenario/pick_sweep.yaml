# Issue 5's sweep: 50 seeded randomized starts of the simulated pick-and-place, NMPC vs the manual
# baseline on the same draws: start pose, object position on its stand, 10% mass mismatch (either
# way), centre-of-mass offset, wind gusts (0.3 N per axis, 1 s correlation), rotor noise, and the
# plant's sensor noise (its defaults: mocap 0.5 mm / IMU noise and biases). Harder than the issue's
# target conditions (sensor noise and mass mismatch), which pick_sweep_no_wind.yaml runs alone.
# docs/scenarios.md.
#   osprey scenario configs/scenarios/pick_sweep.yaml
osprey_scenario: 1
name: pick_sweep
runs: 50
seed: 1000
variants:
  - {name: nmpc, graph: ../graphs/sim_pick_and_place.yaml}
  - {name: manual, graph: ../graphs/sim_pick_and_place_manual.yaml}
randomize:
  plant.initial_position: {uniform: [[-2.0, -0.6, 0.9], [-1.2, 0.6, 1.2]]}
  plant.stand_position: {uniform: [[-0.1, -0.1, 0.82], [0.1, 0.1, 0.92]]}
  plant.mass_scale: {uniform: [0.9, 1.1]}
  plant.base_com_offset: {uniform: [[-0.01, -0.01, -0.01], [0.01, 0.01, 0.01]]}
set:
  plant.wind_gust_std: 0.3
  plant.rotor_noise: 0.02
