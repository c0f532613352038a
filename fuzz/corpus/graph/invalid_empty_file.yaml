# expect: empty_file.yaml:1:1: the graph file is empty
# A graph file with nothing but comments.
