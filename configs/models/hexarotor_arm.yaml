# A hexarotor with a 3-DoF arm (shoulder pitch, elbow pitch, wrist roll):
# u = (Omega_1^2 .. Omega_6^2, tau_shoulder, tau_elbow, tau_wrist).
#
# Rotors: six 10x4.5 in propellers on ~800 kV motors, 4S (same class as quadrotor_arm.yaml,
# where k_t and k_m are derived), hubs on a circle of radius 0.3 m every 60 degrees starting at
# +x, counter-clockwise seen from above, spins alternating so that yaw moments cancel at hover.
#   hover   total mass 2.2 + 0.15 + 0.12 + 0.08 + 0.05 = 2.6 kg needs 6 k_t Omega_h^2 = 2.6 * 9.81 N:
#           Omega_h = sqrt(25.51 N / (6 * 1.4e-5)) = 551 rad/s
#   maximum Omega_max = 1100 rad/s: hover at 0.50 Omega_max.
name: hexarotor_arm
urdf: hexarotor_arm.urdf
base_link: base_link
tip_link: gripper_tip
rotor_defaults:
  axis: [0, 0, 1]
  thrust_constant: 1.4e-5   # k_t [N/(rad/s)^2]
  moment_constant: 2.3e-7   # k_m [N m/(rad/s)^2]
  min_speed: 0.0            # [rad/s]
  max_speed: 1100.0         # [rad/s]
rotors:
  - {name: rotor_0, position: [0.3, 0.0, 0.0], spin: 1}
  - {name: rotor_60, position: [0.15, 0.2598076211353316, 0.0], spin: -1}
  - {name: rotor_120, position: [-0.15, 0.2598076211353316, 0.0], spin: 1}
  - {name: rotor_180, position: [-0.3, 0.0, 0.0], spin: -1}
  - {name: rotor_240, position: [-0.15, -0.2598076211353316, 0.0], spin: 1}
  - {name: rotor_300, position: [0.15, -0.2598076211353316, 0.0], spin: -1}
joint_torque_limits:
  # Holding torque of the shoulder with the arm straight out: about 1.0 N m.
  shoulder: 4.0  # [N m] Dynamixel MX-64-class servo (6 N m stall), derated
  elbow: 2.5     # [N m] MX-28 class
  wrist: 1.5     # [N m] AX-12A class
thrust_curve:
  # PX4's thrust model (docs/frames.md): the collective thrust setpoint u in [0, 1] gives the
  # fraction (1 - f) u + f u^2 of the thrust at max_speed (u = 1 is max_speed). 0.3 is typical of
  # an ESC without RPM control; measure it on a thrust stand. osprey compensates it, so PX4's own
  # THR_MDL_FAC must then stay 0 (its default); with PX4 compensating instead, put 0 here.
  thr_mdl_fac: 0.3
