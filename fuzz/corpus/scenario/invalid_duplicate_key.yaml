# A key given twice.
# expect: duplicate_key.yaml:6:1: duplicate key 'runs' (first given at 
# expect: duplicate_key.yaml:5:1)
osprey_scenario: 1
runs: 2
runs: 3
variants: [{name: a, graph: ../../../configs/graphs/mock_pick_and_place.yaml}]
