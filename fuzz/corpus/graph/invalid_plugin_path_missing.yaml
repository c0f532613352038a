# expect: plugin_path_missing.yaml:4:14: plugin_path entry
# expect: no/such/plugins' is not a directory
osprey: 1
plugin_path: no/such/plugins
duration: 1
nodes:
  - {name: src, plugin: mock_source}
