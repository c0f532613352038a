# expect: fault_unknown_kind.yaml:13:34:
# expect: unknown fault kind 'stop_publishin' (did you mean 'stop_publishing'?); the kinds are 'throw_in_configure'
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
  - {node: src, port: out, kind: stop_publishin, at: 1.0}
