# expect: record_unknown_port.yaml:11:
# expect: node 'src' (plugin 'mock_source') has no output port 'ot' (did you mean 'out'?)
osprey: 1
nodes:
  - name: src
    plugin: mock_source
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
record: [src.ot]
