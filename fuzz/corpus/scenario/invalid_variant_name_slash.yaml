# A variant name is a folder of runs/: no path.
# expect: variant_name_slash.yaml:4:19: variant name 'a/../../b' is not a valid name: character 2 is '/'
osprey_scenario: 1
variants: [{name: a/../../b, graph: ../../../configs/graphs/mock_pick_and_place.yaml}]
