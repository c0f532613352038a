# expect: rate_not_a_number.yaml:6:11: node 'src' 'rate' (Hz) must be a positive finite number, got "fast"
osprey: 1
nodes:
  - name: src
    plugin: mock_source
    rate: "fast"
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
