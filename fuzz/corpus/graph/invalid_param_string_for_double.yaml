# expect: param_string_for_double.yaml:8:
# expect: parameter 'offset' of node 'src' (plugin 'mock_source') must be a finite number, got "high"
osprey: 1
nodes:
  - name: src
    plugin: mock_source
    params:
      offset: high
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
