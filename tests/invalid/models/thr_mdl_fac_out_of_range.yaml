# PX4's THR_MDL_FAC is in [0, 1].
# expect: thr_mdl_fac_out_of_range.yaml:13:16: 'thr_mdl_fac' (PX4's THR_MDL_FAC) must be in [0, 1], got 1.5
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
  thr_mdl_fac: 1.5
