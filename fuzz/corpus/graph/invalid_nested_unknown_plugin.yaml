# expect: nested_unknown_plugin.yaml:8:
# expect: unknown plugin 'mock_solvr' (did you mean 'mock_solver'?)
osprey: 1
nodes:
  - name: planner
    plugin: mock_planner
    params:
      solver: {plugin: mock_solvr}
