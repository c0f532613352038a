# A tab in a node name would corrupt topics.csv and the log file names.
# expect: node_name_tab.yaml:7:12: node name 'a\tb' is not a valid name: character 2 is a tab
# expect: a name is 1 to 64 letters, digits, '_' or '-'
osprey: 1
duration: 1
nodes:
  - {name: "a\tb", plugin: mock_source}
