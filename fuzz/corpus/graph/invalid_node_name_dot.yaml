# expect: node_name_dot.yaml:6:11: node name 'sink.main' is not a valid name: character 5 is '.'
osprey: 1
nodes:
  - name: src
    plugin: mock_source
  - name: sink.main
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
