# expect: position_size.yaml:3:16: marker set field 'leds[0].position': expected a list of 3 numbers
leds:
  - {position: [0, 0]}
