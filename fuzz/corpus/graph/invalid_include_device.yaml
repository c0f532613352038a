# A character device as an include: refused by name, not read (it would never end).
# expect: include_device.yaml:5:5: '/dev/zero' is a character device, not a graph file
# expect: only regular files are read
include:
  - /dev/zero
nodes: []
