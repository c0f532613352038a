# expect: fault_wrong_rate_too_fast.yaml:13:5:
# expect: fault wrong_rate: 'rate' 200 Hz must be below node 'src''s rate 100 Hz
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
  - {node: src, port: out, kind: wrong_rate, rate: 200}
