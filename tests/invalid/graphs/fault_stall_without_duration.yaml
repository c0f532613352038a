# expect: fault_stall_without_duration.yaml:13:5:
# expect: fault stall needs 'duration' (s)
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
  - {node: src, kind: stall, at: 1.0}
