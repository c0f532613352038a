# expect: log_level_unknown.yaml:8:16:
# expect: node 'src' log_level 'warning' is not a level (did you mean 'warn'?)
# expect: expected one of 'trace', 'debug', 'info', 'warn', 'error', 'off'
osprey: 1
nodes:
  - name: src
    plugin: mock_source
    log_level: warning
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
