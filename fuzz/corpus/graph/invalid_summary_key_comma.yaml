# A summary key becomes a column of the scenario tables: a name.
# expect: summary_key_comma.yaml:8:3: summary key 'a,b' is not a valid name: character 2 is ','
osprey: 1
duration: 1
nodes:
  - {name: src, plugin: mock_source}
summary:
  "a,b": src.messages
