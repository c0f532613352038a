# expect: fault_unknown_key.yaml:13:60:
# expect: unknown key 'durration' in a fault (did you mean 'duration'?)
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
  - {node: src, port: out, kind: stop_publishing, at: 1.0, durration: 0.5}
