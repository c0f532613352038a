# expect: record_compression_unknown.yaml:11:
# expect: 'record.compression' must be zstd, lz4 or none
osprey: 1
nodes:
  - name: src
    plugin: mock_source
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
record: {topics: all, format: mcap, compression: gzip}
