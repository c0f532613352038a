# expect: nested_unknown_key.yaml:9:
# expect: unknown key 'parms' in nested plugin 'solver' of node 'planner' (plugin 'mock_planner')
# expect: expected 'plugin' and 'params'
osprey: 1
nodes:
  - name: planner
    plugin: mock_planner
    params:
      solver: {plugin: mock_solver, parms: {u_constant: 0.1}}
