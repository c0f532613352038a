# expect: connection_unknown_port.yaml:11:
# expect: node 'src' (plugin 'mock_source') has no output port 'ot' (did you mean 'out'?)
# expect: its outputs are 'out'
osprey: 1
nodes:
  - name: src
    plugin: mock_source
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.ot, to: sink.in}
