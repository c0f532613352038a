# expect: key_typo.yaml:3:1: unknown key 'variant' in the scenario (did you mean 'variants'?)
osprey_scenario: 1
variant: [{name: a, graph: ../../../configs/graphs/mock_pick_and_place.yaml}]
