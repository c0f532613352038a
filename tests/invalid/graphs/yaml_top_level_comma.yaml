# A top-level comma: yaml-cpp 0.7 LoadAll looped forever on it, allocating until memory ran out.
# expect: yaml_top_level_comma.yaml:3:1: YAML syntax error: unexpected
,'
ab
