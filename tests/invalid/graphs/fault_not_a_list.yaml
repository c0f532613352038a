# expect: fault_not_a_list.yaml:13:3:
# expect: 'faults' must be a list of {node, kind, port, at, duration, ...}
osprey: 1
duration: 2
nodes:
  - name: src
    plugin: mock_source
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
faults:
  node: src
