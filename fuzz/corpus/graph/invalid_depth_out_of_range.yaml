# expect: depth_out_of_range.yaml:9:41: 'depth' must be an integer in [1, 100000]
osprey: 1
nodes:
  - name: src
    plugin: mock_source
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in, depth: 0}
