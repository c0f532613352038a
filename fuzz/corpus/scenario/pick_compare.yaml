# The main job's comparison for the tip-path figure (the paper's Fig. 5): a few starts, NMPC vs
# the manual baseline, no mismatch. scripts/plot_pick_and_place.py --sweep draws it.
osprey_scenario: 1
name: pick_compare
runs: 4
seed: 7
variants:
  - {name: nmpc, graph: ../graphs/sim_pick_and_place.yaml}
  - {name: manual, graph: ../graphs/sim_pick_and_place_manual.yaml}
randomize:
  plant.initial_position: {uniform: [[-2.0, -0.6, 0.9], [-1.2, 0.6, 1.2]]}
