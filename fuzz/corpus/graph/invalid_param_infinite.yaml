# expect: param_infinite.yaml:8:22: parameter 'offset' of node 'src' (plugin 'mock_source') must be a finite number, got inf
osprey: 1
duration: 1
nodes:
  - name: src
    plugin: mock_source
    rate: 10
    params: {offset: .inf}
