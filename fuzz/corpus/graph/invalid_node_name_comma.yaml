# A comma in a node name: topics.csv would get one column too many.
# expect: node_name_comma.yaml:6:12: node name 'a,b' is not a valid name: character 2 is ','
osprey: 1
duration: 1
nodes:
  - {name: "a,b", plugin: mock_source}
