# expect: node 'src' (plugin 'mock_source'): 
# expect: configure_input_error.yaml:11:
# expect: waveform 'script' needs a non-empty 'script' list
osprey: 1
duration: 1
nodes:
  - name: src
    plugin: mock_source
    params:
      waveform: script
      script: []
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
