# two_process.yaml under DDS Security (tests/integration/dds_security_test.cpp, docs/security.md):
# a source on the ground, a sink on the vehicle. The security files come from
# `scripts/osprey-dev certs` in the test's temp dir; vehicle id, domain and protection from the
# environment (the benchmark's secured round trip uses this graph's identities on domain 143).
osprey: 1
name: dds_secure_two_process
duration: 10.0  # long enough for the intruders of dds_security_test.cpp to try while both run
nodes:
  - {name: source, plugin: mock_source, rate: 50, params: {size: 3, waveform: constant, offset: 1.0}}
  - {name: sink, plugin: mock_sink, rate: 50, params: {expect_min_messages: 20}}
connections:
  - from: source.out
    to: sink.in
    depth: 10
    qos: {reliability: reliable, history: 10}
deploy:
  domain: ${OSPREY_DDS_TEST_DOMAIN:-126}
  vehicle_id: ${OSPREY_DDS_TEST_VEHICLE:-uav1}
  security: {dir: "${OSPREY_DDS_TEST_SECURITY:-certs}", protection: "${OSPREY_DDS_TEST_PROTECTION:-encrypt}"}
  processes:
    ground: [source]
    air: [sink]
