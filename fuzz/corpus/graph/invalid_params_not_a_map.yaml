# expect: params_not_a_map.yaml:7:
# expect: node 'src' 'params' must be a map
osprey: 1
nodes:
  - name: src
    plugin: mock_source
    params: [size, 3]
