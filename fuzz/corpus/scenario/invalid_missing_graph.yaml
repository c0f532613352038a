# expect: missing_graph.yaml:5:22:
# expect: variant 'a': no graph file
osprey_scenario: 1
variants:
  - {name: a, graph: no_such_graph.yaml}
