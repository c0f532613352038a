# Helper for ../include_cycle.yaml: includes it back, closing a cycle.
osprey: 1
include:
  - ../include_cycle.yaml
