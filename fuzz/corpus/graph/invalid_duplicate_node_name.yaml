# expect: duplicate_node_name.yaml:10:5: duplicate node name 'src'
# expect: (first defined at
# expect: duplicate_node_name.yaml:6:5)
osprey: 1
nodes:
  - name: src
    plugin: mock_source
  - name: sink
    plugin: mock_sink
  - name: src
    plugin: mock_vision
connections:
  - {from: src.out, to: sink.in}
