# A metric heads a column of results.csv.
# expect: metric_comma.yaml:4:11: metric 'a,b' is not a valid name: character 2 is ','
osprey_scenario: 1
metrics: ["a,b"]
variants: [{name: a, graph: ../../../configs/graphs/mock_pick_and_place.yaml}]
