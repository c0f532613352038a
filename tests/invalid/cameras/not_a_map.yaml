%YAML:1.0
---
- 1
- 2
# expect: a camera calibration must be a map
