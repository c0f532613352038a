# A key given twice.
# expect: duplicate_key.yaml:5:1: duplicate key 'name' (first given at 
# expect: duplicate_key.yaml:4:1)
name: a
name: b
