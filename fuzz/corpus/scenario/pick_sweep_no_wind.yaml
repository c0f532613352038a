# Issue 5's target conditions: pick_sweep.yaml without the wind gusts (same draws of start pose,
# object position, 10% mass mismatch, centre-of-mass offset, rotor noise and sensor noise).
#   osprey scenario configs/scenarios/pick_sweep_no_wind.yaml
osprey_scenario: 1
name: pick_sweep_no_wind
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
  plant.wind_gust_std: 0.0
  plant.rotor_noise: 0.02
