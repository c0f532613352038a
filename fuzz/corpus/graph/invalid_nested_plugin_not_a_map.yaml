# expect: nested_plugin_not_a_map.yaml:8:
# expect: parameter 'solver' of node 'planner' (plugin 'mock_planner') must be {plugin: NAME, params: {...}} naming a solver plugin, got "mock_solver"
osprey: 1
nodes:
  - name: planner
    plugin: mock_planner
    params:
      solver: mock_solver
