# expect: node_missing_name.yaml:6:5: a node is missing required key 'name'
osprey: 1
nodes:
  - name: src
    plugin: mock_source
  - plugin: mock_sink
    rate: 100
connections:
  - {from: src.out, to: sink.in}
