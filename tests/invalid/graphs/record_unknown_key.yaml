# expect: record_unknown_key.yaml:11:
# expect: unknown key 'fromat' in 'record' (did you mean 'format'?)
osprey: 1
nodes:
  - name: src
    plugin: mock_source
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
record: {topics: all, fromat: mcap}
