# A randomized key heads a column of results.csv.
# expect: randomize_key_comma.yaml:5:3: randomize key 'plant.m,x': component 'm,x' is not a valid name
osprey_scenario: 1
randomize:
  "plant.m,x": {uniform: [0, 1]}
variants: [{name: a, graph: ../../../configs/graphs/mock_pick_and_place.yaml}]
