# expect: required_input_unconnected.yaml:6:5: required input 'ctrl.state' (osprey.msg.Vector) is not connected
osprey: 1
nodes:
  - name: ref
    plugin: mock_source
  - name: ctrl
    plugin: mock_controller
connections:
  - {from: ref.out, to: ctrl.reference}
