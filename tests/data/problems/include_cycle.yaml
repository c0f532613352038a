# expect: include cycle: include_cycle.yaml -> include_cycle.yaml
osprey_problem: 1
include: include_cycle.yaml
horizon: 50
