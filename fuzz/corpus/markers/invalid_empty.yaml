# expect: empty.yaml:1:1: the marker set file is empty
