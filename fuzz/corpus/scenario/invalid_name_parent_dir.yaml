# A scenario name is the default output folder out/<name>: "../" must never write outside it.
# expect: name_parent_dir.yaml:4:7: scenario name '../escape' is not a valid name: character 1 is '.'
osprey_scenario: 1
name: ../escape
variants: [{name: a, graph: ../../../configs/graphs/mock_pick_and_place.yaml}]
