# A run longer than a year.
# expect: duration_too_long.yaml:4:11: 'duration' must be a duration in (0, 3.15576e+07] s (one year), got 1e+300
osprey_scenario: 1
duration: 1e300
variants: [{name: a, graph: ../../../configs/graphs/mock_pick_and_place.yaml}]
