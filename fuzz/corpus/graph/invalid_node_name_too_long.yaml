# A name longer than 64 characters.
# expect: node_name_too_long.yaml:7:12: node name 'nnnn
# expect: is not a valid name: it has 65 characters, more than 64
osprey: 1
duration: 1
nodes:
  - {name: nnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnn, plugin: mock_source}
