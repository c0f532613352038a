# expect: fault_input_port.yaml:13:24:
# expect: 'sink.in' is an input port, but a fault's 'port' must be an output
osprey: 1
duration: 2
nodes:
  - name: src
    plugin: mock_source
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
faults:
  - {node: sink, port: in, kind: delay, periods: 2}
