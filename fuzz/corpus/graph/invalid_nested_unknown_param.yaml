# expect: nested_unknown_param.yaml:9:
# expect: unknown parameter 'u_constnt' for node 'planner' (plugin 'mock_planner')'s solver ('mock_solver') (did you mean 'u_constant'?)
# expect: expected one of 'u_constant', 'status', 'iterations'
osprey: 1
nodes:
  - name: planner
    plugin: mock_planner
    params:
      solver: {plugin: mock_solver, params: {u_constnt: 0.1}}
