# The third-party plugin in a graph with the installed mocks; the sink asserts its output.
osprey: 1
name: third_party_example
duration: 1.0
nodes:
  - {name: src, plugin: mock_source, rate: 50, params: {size: 2, offset: 1.5}}
  - {name: scale, plugin: tp_scale, rate: 50, params: {gain: -2.0}}
  - {name: sink, plugin: mock_sink, rate: 50, params: {expect_min_messages: 49, expect_last: [-3.0, -3.0]}}
connections:
  - {from: src.out, to: scale.in}
  - {from: scale.out, to: sink.in}
