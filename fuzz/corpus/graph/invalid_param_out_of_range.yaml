# expect: param_out_of_range.yaml:10:
# expect: parameter 'alpha' of node 'est' (plugin 'mock_estimator') = 1.5 is out of range [0, 1]
osprey: 1
nodes:
  - name: src
    plugin: mock_source
  - name: est
    plugin: mock_estimator
    params:
      alpha: 1.5
connections:
  - {from: src.out, to: est.measurement}
