# expect: missing_grasp_point.yaml:2:1: the marker set is missing required key 'grasp_point'
leds:
  - {position: [0, 0, 0]}
  - {position: [0, 1, 0]}
  - {position: [0, 0, 1]}
  - {position: [0, 1, 1]}
