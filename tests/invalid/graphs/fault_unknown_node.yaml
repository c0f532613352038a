# expect: fault_unknown_node.yaml:13:12:
# expect: fault stop_publishing names unknown node 'scr' (did you mean 'src'?)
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
  - {node: scr, port: out, kind: stop_publishing, at: 1.0}
