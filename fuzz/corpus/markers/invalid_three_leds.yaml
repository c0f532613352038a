# expect: three_leds.yaml:3:3: marker set field 'leds': has 3 LEDs; a pose needs at least 4 (PnP)
leds:
  - {position: [0, 0, 0]}
  - {position: [0, 1, 0]}
  - {position: [0, 0, 1]}
grasp_point: {position: [0, 0, 0]}
