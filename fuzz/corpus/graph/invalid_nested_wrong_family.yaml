# expect: nested_wrong_family.yaml:8:
# expect: parameter 'dynamics' of node 'planner' (plugin 'mock_planner') needs a dynamics_model plugin, but 'mock_solver' is a solver
osprey: 1
nodes:
  - name: planner
    plugin: mock_planner
    params:
      dynamics: {plugin: mock_solver}
