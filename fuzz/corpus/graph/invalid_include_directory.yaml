# expect: include_directory.yaml:5:5: '
# expect: includes' is a directory, not a graph file
osprey: 1
include:
  - includes
duration: 1
