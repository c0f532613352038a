# expect: rate_too_low.yaml:8:11: node 'src' 'rate' (Hz) = 1e-12 Hz is outside [0.001, 1e9] Hz
osprey: 1
duration: 1
nodes:
  - name: src
    plugin: mock_source
    # a period of 31,000 years is a typo
    rate: 1e-12
