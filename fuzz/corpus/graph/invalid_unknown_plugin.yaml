# expect: unknown_plugin.yaml:6:13: node 'src': unknown plugin 'mock_sorce' (did you mean 'mock_source'?)
# expect: searched
osprey: 1
nodes:
  - name: src
    plugin: mock_sorce
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
