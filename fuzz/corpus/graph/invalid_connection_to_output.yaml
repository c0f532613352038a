# expect: connection_to_output.yaml:12:
# expect: 'est.state' is an output port, but a connection's 'to' must be an input
# expect: inputs of 'est' are 'measurement'
osprey: 1
nodes:
  - name: src
    plugin: mock_source
  - name: est
    plugin: mock_estimator
connections:
  - {from: src.out, to: est.measurement}
  - {from: src.out, to: est.state}
