# expect: algorithm_plugin_as_node.yaml:10:13: plugin 'mock_solver' is a solver (an algorithm, not a graph node)
# expect: e.g. solver: {plugin: mock_solver, params: {...}}
osprey: 1
nodes:
  - name: src
    plugin: mock_source
  - name: sink
    plugin: mock_sink
  - name: solver
    plugin: mock_solver
connections:
  - {from: src.out, to: sink.in}
