# A connection whose node name has a tab.
# expect: connection_node_tab.yaml:9:12: 'from': node 's\trc' is not a valid name: character 2 is a tab
osprey: 1
duration: 1
nodes:
  - {name: src, plugin: mock_source}
  - {name: sink, plugin: mock_sink}
connections:
  - {from: "s\trc.out", to: sink.in}
