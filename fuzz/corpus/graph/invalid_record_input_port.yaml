# expect: record_input_port.yaml:9:10: 'sink.in' is an input port, but a record entry must be an output
osprey: 1
duration: 1
nodes:
  - {name: src, plugin: mock_source}
  - {name: sink, plugin: mock_sink}
connections:
  - {from: src.out, to: sink.in}
record: [sink.in]
