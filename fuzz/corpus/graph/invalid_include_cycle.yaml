# expect: cycle_back.yaml:4:5: include cycle: include_cycle.yaml -> cycle_back.yaml -> include_cycle.yaml
# expect: include_cycle.yaml
osprey: 1
include:
  - includes/cycle_back.yaml
nodes:
  - name: src
    plugin: mock_source
