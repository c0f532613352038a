# expect: port_ref_no_dot.yaml:9:12: 'from' 'src' must be NODE.PORT
osprey: 1
nodes:
  - name: src
    plugin: mock_source
  - name: sink
    plugin: mock_sink
connections:
  - {from: src, to: sink.in}
