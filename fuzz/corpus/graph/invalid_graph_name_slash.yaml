# The graph's name is part of DDS topic names and reports: a name, not a path.
# expect: graph_name_slash.yaml:4:7: graph name '../up' is not a valid name: character 1 is '.'
osprey: 1
name: ../up
nodes:
  - {name: src, plugin: mock_source}
