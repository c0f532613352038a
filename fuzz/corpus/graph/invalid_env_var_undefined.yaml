# expect: env_var_undefined.yaml:7:11: environment variable 'OSPREY_TEST_UNDEFINED_RATE' is not set
# expect: set it or write ${OSPREY_TEST_UNDEFINED_RATE:-default}
osprey: 1
nodes:
  - name: src
    plugin: mock_source
    rate: ${OSPREY_TEST_UNDEFINED_RATE}
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
