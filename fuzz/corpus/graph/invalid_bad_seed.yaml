# expect: bad_seed.yaml:3:7: 'seed' must be a non-negative integer
osprey: 1
seed: -3
nodes:
  - name: src
    plugin: mock_source
