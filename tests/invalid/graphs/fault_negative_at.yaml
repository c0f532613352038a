# expect: fault_negative_at.yaml:13:42:
# expect: a fault's 'at' (s) must be >= 0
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
  - {node: src, kind: throw_in_step, at: -1}
