# expect: node_unknown_key.yaml:8:5:
# expect: unknown key 'parms' in a node (did you mean 'params'?)
# expect: expected one of 'name', 'plugin', 'rate', 'log_level', 'params', 'doc'
osprey: 1
nodes:
  - name: src
    plugin: mock_source
    parms: {size: 3}
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
