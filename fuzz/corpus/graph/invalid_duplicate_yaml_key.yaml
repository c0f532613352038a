# expect: duplicate_yaml_key.yaml:7:5: duplicate key 'rate'
osprey: 1
nodes:
  - name: src
    plugin: mock_source
    rate: 50
    rate: 100
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
