# expect: connection_from_input.yaml:14:
# expect: 'est.measurement' is an input port, but a connection's 'from' must be an output
# expect: outputs of 'est' are 'state'
osprey: 1
nodes:
  - name: src
    plugin: mock_source
  - name: est
    plugin: mock_estimator
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: est.measurement}
  - {from: est.measurement, to: sink.in}
