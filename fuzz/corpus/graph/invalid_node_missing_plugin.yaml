# expect: node_missing_plugin.yaml:6:5: node 'sink' is missing required key 'plugin'
osprey: 1
nodes:
  - name: src
    plugin: mock_source
  - name: sink
    rate: 100
connections:
  - {from: src.out, to: sink.in}
