# expect: marker set field 'leds': the LEDs lie on one line; a pose needs them spread in 2-D at least
# expect: collinear.yaml:4:3:
leds:
  - {position: [0, 0, 0]}
  - {position: [0, 1, 0]}
  - {position: [0, 2, 0]}
  - {position: [0, 3, 0]}
grasp_point: {position: [0, 0, 0]}
