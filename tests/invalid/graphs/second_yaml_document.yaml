# expect: second_yaml_document.yaml:7:1: a second YAML document ('---')
osprey: 1
duration: 1
nodes:
  - {name: src, plugin: mock_source}
---
nodes:
  - {name: other, plugin: mock_sorce}
