# expect: bad_version.yaml:3:9: unsupported graph format version
# expect: expected 'osprey: 1'
osprey: 2
nodes:
  - name: src
    plugin: mock_source
