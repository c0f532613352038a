# expect: include_set_unknown_node.yaml:6:
# expect: override names unknown node 'scr' (did you mean 'src'?)
osprey: 1
include:
  - file: includes/source_only.yaml
    set: {scr.rate: 20}
