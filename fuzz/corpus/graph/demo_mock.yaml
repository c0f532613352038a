# Demo graph of mock plugins: a closed loop plant -> estimator -> controller -> plant, a planner
# with nested algorithm plugins, a vision mock and a sink that asserts what it received.
osprey: 1
name: demo_mock
seed: 7
duration: 5.0
nodes:
  - name: plant
    plugin: mock_hardware_driver
    rate: 200
    params: {initial: [0.0, 0.0, 0.0], gain: 1.0, noise_std: 0.001}
  - name: estimator
    plugin: mock_estimator
    rate: 200
    params: {alpha: 0.5}
  - name: reference
    plugin: mock_source
    rate: 50
    params: {size: 3, waveform: sine, amplitude: 0.5, frequency_hz: 0.2, offset: 1.0}
  - name: controller
    plugin: mock_controller
    rate: 250
    params: {kp: 4.0, limit: 2.0}
  - name: planner
    plugin: mock_planner
    rate: 10
    params:
      horizon: 20
      dt: 0.05
      dynamics: {plugin: mock_dynamics, params: {size: 3, damping: 0.1}}
      solver: {plugin: mock_solver, params: {u_constant: 0.1}}
  - name: camera
    plugin: mock_vision
    rate: 30
    params: {position: [1.5, 0.0, 1.0], noise_std: 0.002, drop_every: 10}
  - name: sink
    plugin: mock_sink
    rate: 100
    params: {expect_min_messages: 100}
connections:
  - {from: plant.sensor, to: estimator.measurement}
  - {from: estimator.state, to: controller.state}
  - {from: reference.out, to: controller.reference}
  - {from: controller.command, to: plant.command}
  - {from: estimator.state, to: sink.in, depth: 4}
record: all
