# expect: node_name_dot.yaml:6:11: node name 'sink.main' must be non-empty without '.', ' ', '/', '='
osprey: 1
nodes:
  - name: src
    plugin: mock_source
  - name: sink.main
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
