# Helper for ../include_set_unknown_node.yaml: one valid node, 'src'.
osprey: 1
nodes:
  - name: src
    plugin: mock_source
