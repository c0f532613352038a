# The paper's quadrotor with a 2-DoF arm (paper §II, §IV-A): "+" rotor layout, controls
# u = (Omega_1^2 .. Omega_4^2, tau_1, tau_2).
#
# Rotor constants (a 3DR-class quadrotor lifting a 1 kg payload, 10x4.5 in propellers on
# ~800 kV motors, 4S battery):
#   thrust  T = k_t Omega^2 with k_t = C_T rho D^4 / (4 pi^2)
#           = 0.11 * 1.225 kg/m^3 * (0.254 m)^4 / 39.48 = 1.4e-5 N/(rad/s)^2
#   moment  Q = k_m Omega^2 with k_m = k_t * (C_Q D / C_T) = 1.4e-5 * 0.0166 m = 2.3e-7 N m/(rad/s)^2
#           (C_Q = C_P / 2 pi = 0.045 / 6.28 = 0.0072)
#   hover   total mass 1.4 + 0.1 + 0.1 + 0.03 = 1.63 kg needs 4 k_t Omega_h^2 = 1.63 * 9.81 N:
#           Omega_h = sqrt(15.99 N / (4 * 1.4e-5)) = 534 rad/s (5100 rpm)
#   maximum Omega_max = 1070 rad/s (10200 rpm, what an 800 kV motor reaches under load on 4S):
#           hover at 0.50 Omega_max, i.e. at a quarter of the maximum thrust; the maximum total
#           thrust 4 * 1.4e-5 * 1070^2 = 64 N also lifts the 1 kg payload (26 N) with margin.
#   minimum 0: the ESC may stop a motor (set an idle speed here if yours enforces one).
#   arm length l = 0.25 m (hub to centre), rotor plane through the base link origin.
# With this ordering (+x, -y, -x, +y) and spins (+1, -1, +1, -1), B equals the paper's B.
name: quadrotor_arm
urdf: quadrotor_arm.urdf
base_link: base_link
tip_link: gripper_tip
rotor_defaults:
  axis: [0, 0, 1]
  thrust_constant: 1.4e-5   # k_t [N/(rad/s)^2]
  moment_constant: 2.3e-7   # k_m [N m/(rad/s)^2]
  min_speed: 0.0            # [rad/s]
  max_speed: 1070.0         # [rad/s]
rotors:
  # spin +1: propeller turns clockwise seen from above, its reaction moment on the body is +z.
  - {name: front, position: [0.25, 0.0, 0.0], spin: 1}
  - {name: right, position: [0.0, -0.25, 0.0], spin: -1}
  - {name: back, position: [-0.25, 0.0, 0.0], spin: 1}
  - {name: left, position: [0.0, 0.25, 0.0], spin: -1}
joint_torque_limits:
  # Holding torques with the arm straight out: 0.49 N m (joint 1), 0.18 N m (joint 2).
  joint_1: 2.5   # [N m] stall torque of a Dynamixel MX-28-class servo at 12 V
  joint_2: 1.5   # [N m] stall torque of a Dynamixel AX-12A-class servo at 12 V
thrust_curve:
  # PX4's thrust model (docs/frames.md): the collective thrust setpoint u in [0, 1] gives the
  # fraction (1 - f) u + f u^2 of the thrust at max_speed (u = 1 is max_speed). 0.3 is typical of
  # an ESC without RPM control; measure it on a thrust stand. osprey compensates it, so PX4's own
  # THR_MDL_FAC must then stay 0 (its default); with PX4 compensating instead, put 0 here.
  thr_mdl_fac: 0.3
