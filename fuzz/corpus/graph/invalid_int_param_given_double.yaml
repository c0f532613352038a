# expect: int_param_given_double.yaml:8:20: parameter 'size' of node 'src' (plugin 'mock_source') must be an integer, got 3.0
osprey: 1
duration: 1
nodes:
  - name: src
    plugin: mock_source
    rate: 10
    params: {size: 3.0}
