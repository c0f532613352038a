# expect: include_missing_file.yaml:6:
# expect: included file '
# expect: includes/no_such_file.yaml' does not exist
osprey: 1
include:
  - includes/no_such_file.yaml
nodes:
  - name: src
    plugin: mock_source
