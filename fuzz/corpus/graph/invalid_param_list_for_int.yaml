# expect: param_list_for_int.yaml:8:
# expect: parameter 'size' of node 'src' (plugin 'mock_source') must be an integer, got [1, 2]
osprey: 1
nodes:
  - name: src
    plugin: mock_source
    params:
      size: [1, 2]
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
