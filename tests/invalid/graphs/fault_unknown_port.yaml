# expect: fault_unknown_port.yaml:13:23:
# expect: node 'src' (plugin 'mock_source') has no output port 'uot' (did you mean 'out'?)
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
  - {node: src, port: uot, kind: nan_output, at: 1.0}
