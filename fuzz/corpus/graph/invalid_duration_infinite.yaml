# expect: duration_infinite.yaml:3:11: 'duration' must be a positive finite number, got inf
osprey: 1
duration: .inf
nodes:
  - {name: src, plugin: mock_source}
