# A record entry whose port name has a comma.
# expect: record_port_comma.yaml:8:5: a record entry: port 'out,x' is not a valid name: character 4 is ','
osprey: 1
duration: 1
nodes:
  - {name: src, plugin: mock_source}
record:
  - "src.out,x"
