# expect: top_key_typo.yaml:10:1:
# expect: unknown key 'conections' in the graph (did you mean 'connections'?)
# expect: expected one of 'osprey', 'name', 'description', 'seed', 'duration', 'plugin_path', 'include', 'nodes', 'connections', 'record'
osprey: 1
nodes:
  - name: src
    plugin: mock_source
  - name: sink
    plugin: mock_sink
conections:
  - {from: src.out, to: sink.in}
