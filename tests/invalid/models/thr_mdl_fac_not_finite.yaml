# A non-finite thrust curve factor.
# expect: thr_mdl_fac_not_finite.yaml:13:16: 'thr_mdl_fac' must be a finite number, got ".nan"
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
  thr_mdl_fac: .nan
