# 1e12 s overflowed the nanosecond clock ("sim -9.22337e+09 s", exit 0): bounded at one year.
# expect: duration_too_long.yaml:4:11: 'duration' must be a duration in (0, 3.15576e+07] s (one year), got 1e+12
osprey: 1
duration: 1e12
nodes:
  - {name: src, plugin: mock_source}
