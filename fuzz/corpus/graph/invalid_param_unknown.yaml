# expect: param_unknown.yaml:10:
# expect: unknown parameter 'amplitdue' for node 'src' (plugin 'mock_source') (did you mean 'amplitude'?)
# expect: expected one of 'size', 'waveform', 'offset', 'amplitude'
osprey: 1
nodes:
  - name: src
    plugin: mock_source
    params:
      size: 3
      amplitdue: 2.0
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
