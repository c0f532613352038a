# expect: record_format_unknown.yaml:11:
# expect: 'record.format' must be csv, mcap or both, not 'rosbag'
osprey: 1
nodes:
  - name: src
    plugin: mock_source
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
record: {topics: all, format: rosbag}
