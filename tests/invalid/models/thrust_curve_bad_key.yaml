# A misspelt key of thrust_curve.
# expect: thrust_curve_bad_key.yaml:14:3: unknown key 'thr_mdl_fact' in thrust_curve
# expect: did you mean 'thr_mdl_fac'?
urdf: ../../../configs/models/quadrotor.urdf
base_link: base_link
tip_link: base_link
rotor_defaults: {thrust_constant: 1.4e-5, moment_constant: 2.3e-7, min_speed: 0, max_speed: 1070}
rotors:
  - {position: [0.25, 0, 0], spin: 1}
  - {position: [0, -0.25, 0], spin: -1}
  - {position: [-0.25, 0, 0], spin: 1}
  - {position: [0, 0.25, 0], spin: -1}
thrust_curve:
  thr_mdl_fact: 0.3
