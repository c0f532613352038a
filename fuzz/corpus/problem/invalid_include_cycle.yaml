# expect: include cycle: include_cycle.yaml -> include_cycle.yaml
# expect: include_cycle.yaml:4:10:
osprey_problem: 1
include: include_cycle.yaml
horizon: 50
