# expect: uniform_lo_above_hi.yaml:4:
# expect: randomize 'x': needs LO <= HI
variants: [{name: a, graph: ../../../configs/graphs/mock_pick_and_place.yaml}]
randomize: {x: {uniform: [2, 1]}}
