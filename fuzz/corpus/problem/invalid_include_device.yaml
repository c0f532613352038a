# expect: include_device.yaml:3:10: '/dev/zero' is a character device, not a problem file
osprey_problem: 1
include: /dev/zero
