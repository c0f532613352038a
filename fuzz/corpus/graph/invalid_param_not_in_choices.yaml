# expect: param_not_in_choices.yaml:9:
# expect: parameter 'waveform' of node 'src' (plugin 'mock_source') = 'sinus' is not allowed (did you mean 'sine'?)
# expect: expected one of 'constant', 'ramp', 'sine', 'script'
osprey: 1
nodes:
  - name: src
    plugin: mock_source
    params:
      waveform: sinus
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
