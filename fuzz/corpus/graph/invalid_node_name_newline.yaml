# A newline in a node name.
# expect: node_name_newline.yaml:6:12: node name 'a\nb' is not a valid name: character 2 is a newline
osprey: 1
duration: 1
nodes:
  - {name: "a\nb", plugin: mock_source}
