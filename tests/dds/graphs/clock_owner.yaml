# The two-process split of two_process.yaml with `clock: ground`: the ground (the clock owner)
# waits for the air's heartbeats before its clock starts, so the air, started later, gets the
# ground's first messages (tests/integration/dds_deploy_test.cpp). 50 Hz for 2 s: 100 messages.
osprey: 1
name: dds_clock_owner
duration: 2.0
nodes:
  - {name: source, plugin: mock_source, rate: 50, params: {size: 1, waveform: constant, offset: 1.0}}
  - {name: sink, plugin: mock_sink, rate: 50}
connections:
  - {from: source.out, to: sink.in, depth: 20, qos: {reliability: reliable, history: 20}}
deploy:
  domain: 122
  vehicle_id: ${OSPREY_DDS_TEST_VEHICLE}
  clock: ground
  processes:
    ground: [source]
    air: [sink]
