# A quick sweep on the ideal manipulator (no physics): the mission and the manual baseline from
# randomized starts and object positions. docs/scenarios.md.
osprey_scenario: 1
name: mock_pick_sweep
runs: 8
seed: 100
variants:
  - {name: manual, graph: ../graphs/mock_pick_and_place.yaml}
randomize:
  plant.initial_position: {uniform: [[-2.0, -0.5, 0.9], [-1.2, 0.5, 1.2]]}
  plant.object_position: {uniform: [[-0.1, -0.1, 0.85], [0.1, 0.1, 0.95]]}
