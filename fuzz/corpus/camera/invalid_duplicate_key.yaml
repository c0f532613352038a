%YAML:1.0
---
# OpenCV's reader keeps one of two values of a key silently: the input layer refuses it first.
# expect: duplicate_key.yaml:8:1: duplicate key 'image_width' (first given at 
# expect: duplicate_key.yaml:6:1)
image_width: 640
image_height: 480
image_width: 320
