# The paper's quadrotor without the arm (paper §II): "+" layout, u = (Omega_1^2 .. Omega_4^2).
# Same motors and propellers as quadrotor_arm.yaml (see the derivation there):
#   k_t = 1.4e-5 N/(rad/s)^2, k_m = 2.3e-7 N m/(rad/s)^2, l = 0.25 m, Omega_max = 1070 rad/s.
#   hover of 1.4 kg: Omega_h = sqrt(1.4 * 9.81 / (4 * 1.4e-5)) = 495 rad/s = 0.46 Omega_max.
name: quadrotor
urdf: quadrotor.urdf
base_link: base_link
tip_link: payload_hook
rotor_defaults:
  axis: [0, 0, 1]
  thrust_constant: 1.4e-5
  moment_constant: 2.3e-7
  min_speed: 0.0
  max_speed: 1070.0
rotors:
  - {name: front, position: [0.25, 0.0, 0.0], spin: 1}
  - {name: right, position: [0.0, -0.25, 0.0], spin: -1}
  - {name: back, position: [-0.25, 0.0, 0.0], spin: 1}
  - {name: left, position: [0.0, 0.25, 0.0], spin: -1}
thrust_curve:
  # PX4's thrust model (docs/frames.md): the collective thrust setpoint u in [0, 1] gives the
  # fraction (1 - f) u + f u^2 of the thrust at max_speed (u = 1 is max_speed). 0.3 is typical of
  # an ESC without RPM control; measure it on a thrust stand. osprey compensates it, so PX4's own
  # THR_MDL_FAC must then stay 0 (its default); with PX4 compensating instead, put 0 here.
  thr_mdl_fac: 0.3
