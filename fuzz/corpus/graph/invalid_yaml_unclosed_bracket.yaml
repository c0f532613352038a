# expect: yaml_unclosed_bracket.yaml:
# expect: YAML syntax error: end of map flow not found
osprey: 1
nodes:
  - name: src
    plugin: mock_source
    params: {size: 3, waveform: sine
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
