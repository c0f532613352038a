# A NaN duration.
# expect: duration_nan.yaml:4:11: 'duration' must be a positive finite number, got
osprey: 1
duration: .nan
nodes:
  - {name: src, plugin: mock_source}
