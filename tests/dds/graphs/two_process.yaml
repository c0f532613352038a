# A source on the ground and a sink on the vehicle, one connection between them over DDS
# (tests/integration/dds_deploy_test.cpp). The vehicle id comes from the environment so that
# parallel test runs, and several vehicles, share domain 122 without crosstalk.
osprey: 1
name: dds_two_process
duration: 2.0
nodes:
  - {name: source, plugin: mock_source, rate: 50, params: {size: 3, waveform: constant, offset: 1.0}}
  - {name: sink, plugin: mock_sink, rate: 50, params: {expect_min_messages: 20}}
connections:
  - from: source.out
    to: sink.in
    depth: 10
    qos:
      reliability: ${OSPREY_DDS_TEST_RELIABILITY}
      history: 10
deploy:
  domain: 122
  vehicle_id: ${OSPREY_DDS_TEST_VEHICLE}
  processes:
    ground: [source]
    air: [sink]
