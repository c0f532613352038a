# ".." as a node name: log/...csv file names are built from node names.
# expect: node_name_parent_dir.yaml:6:12: node name '..' is not a valid name: character 1 is '.'
osprey: 1
duration: 1
nodes:
  - {name: "..", plugin: mock_source}
