# expect: rate_negative.yaml:6:11: node 'src' 'rate' (Hz) must be a positive finite number, got -5
osprey: 1
nodes:
  - name: src
    plugin: mock_source
    rate: -5
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
