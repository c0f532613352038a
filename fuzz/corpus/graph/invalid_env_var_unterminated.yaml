# expect: env_var_unterminated.yaml:7:11: unterminated '${' in '${SRC_RATE:-50'
# expect: expected ${NAME} or ${NAME:-default}
osprey: 1
nodes:
  - name: src
    plugin: mock_source
    rate: ${SRC_RATE:-50
