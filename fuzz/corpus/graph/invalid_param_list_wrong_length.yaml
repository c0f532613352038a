# expect: param_list_wrong_length.yaml:8:
# expect: parameter 'position' of node 'camera' (plugin 'mock_vision') must have 3 elements, got 2
osprey: 1
nodes:
  - name: camera
    plugin: mock_vision
    params:
      position: [1.0, 2.0]
  - name: sink
    plugin: mock_sink
connections:
  - {from: camera.detection, to: sink.in}
