# A NUL byte in a node name (it would cut the log file name short).
# expect: node_name_nul.yaml:6:12: node name 'a\0b' is not a valid name: character 2 is a NUL byte
osprey: 1
duration: 1
nodes:
  - {name: "a\0b", plugin: mock_source}
