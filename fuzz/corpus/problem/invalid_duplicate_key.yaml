# A key given twice.
# expect: duplicate_key.yaml:6:1: duplicate key 'horizon' (first given at 
# expect: duplicate_key.yaml:5:1)
osprey_problem: 1
horizon: 50
horizon: 60
