# expect: yaml_bad_indentation.yaml:7:
# expect: YAML syntax error: illegal map value
osprey: 1
nodes:
  - name: src
    plugin: mock_source
     rate: 50
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
