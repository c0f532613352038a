not: [a calibration
# expect: not_a_calibration.yaml
