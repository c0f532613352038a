# expect: connection_unknown_node.yaml:10:
# expect: unknown node 'snk' in 'snk.in' (did you mean 'sink'?)
osprey: 1
nodes:
  - name: src
    plugin: mock_source
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: snk.in}
