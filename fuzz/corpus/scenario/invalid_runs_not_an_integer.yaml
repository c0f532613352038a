# expect: runs_not_an_integer.yaml:3:7: 'runs' must be an integer in [1, 100000], got "many"
osprey_scenario: 1
runs: many
variants: [{name: a, graph: ../../../configs/graphs/mock_pick_and_place.yaml}]
