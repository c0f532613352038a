# expect: fault_after_duration.yaml:13:5:
# expect: fault stop_publishing of src.out at 5 s starts after the run's duration 2 s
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
  - {node: src, port: out, kind: stop_publishing, at: 5}
