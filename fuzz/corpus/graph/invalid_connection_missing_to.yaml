# expect: connection_missing_to.yaml:9:5: a connection is missing required key 'to'
osprey: 1
nodes:
  - name: src
    plugin: mock_source
  - name: sink
    plugin: mock_sink
connections:
  - from: src.out
    depth: 2
