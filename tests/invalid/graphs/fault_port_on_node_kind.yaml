# expect: fault_port_on_node_kind.yaml:13:23:
# expect: fault throw_in_step takes no 'port': it acts on the whole node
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
  - {node: src, port: out, kind: throw_in_step, at: 1.0}
