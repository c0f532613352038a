# expect: fault_delay_zero_periods.yaml:13:50:
# expect: delay 'periods' must be an integer in [1, 100000]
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
  - {node: src, port: out, kind: delay, periods: 0}
