// The emulator's own position controller, for the modes in which PX4 flies itself (AUTO.LOITER:
// hold a position; AUTO.LAND: descend at a fixed speed): a PD cascade in PX4's shape (position P
// -> velocity setpoint, clamped; velocity P, plus a bounded integral on the vertical axis, ->
// acceleration), turned into an attitude and collective-thrust setpoint for the control core
// (autopilot_control.hpp) the way a multicopter's position controller does: the thrust vector
// m (a - g) gives the body z axis and the force, the yaw setpoint completes the attitude.
// Not PX4's controller (no jerk-limited trajectory, no hover-thrust estimator): a plain, documented
// stand-in. PX4 frames: NED positions and velocities, attitudes LOCAL_NED <- BODY_FRD (w, x, y, z).
// Allocation-free.
#pragma once

#include <Eigen/Core>

#include "autopilot_control.hpp"
#include "osprey/multibody/thrust_curve.hpp"

namespace osprey::px4_emulator {

struct PositionGains {
  Eigen::Vector3d position_p = Eigen::Vector3d(0.95, 0.95, 1.0);  ///< MPC_XY_P, MPC_Z_P [1/s]
  Eigen::Vector3d velocity_p = Eigen::Vector3d(1.8, 1.8, 4.0);    ///< MPC_XY_VEL_P_ACC, MPC_Z_VEL_P_ACC [1/s]
  double velocity_i_z = 2.0;                                      ///< vertical velocity integral [1/s^2]
  double integral_limit_z = 3.0;                                  ///< bound of that integral [m/s^2]
  double max_speed_xy = 2.0;                                      ///< velocity setpoint limits [m/s]
  double max_speed_z = 1.0;
  double max_tilt = 0.6;  ///< [rad] (about 35 degrees, MPC_TILTMAX_AIR)
};

/// What the controller needs of the vehicle's estimate (NED).
struct PositionEstimate {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector4d q = Eigen::Vector4d(1.0, 0.0, 0.0, 0.0);  ///< LOCAL_NED <- BODY_FRD
};

class PositionControl {
 public:
  /// `mass` [kg] and `gravity` [m/s^2] of the airframe, its collective thrust curve.
  PositionControl(double mass, double gravity, const multibody::ThrustCurve& curve, const PositionGains& gains = {});

  /// Clears the integral (entering a mode).
  void reset() { integral_z_ = 0.0; }

  /// Holds `target` (NED) with heading `yaw` [rad, NED]; when `descend_speed` > 0 the vertical
  /// axis follows that downward speed [m/s] instead of the target's z.
  AttitudeThrustSetpoint step(const PositionEstimate& estimate, const Eigen::Vector3d& target, double yaw,
                              double descend_speed, double dt);

  /// The normalised thrust that holds the airframe's weight.
  double hover_thrust() const { return curve_.command(mass_ * gravity_); }

 private:
  double mass_;
  double gravity_;
  multibody::ThrustCurve curve_;
  PositionGains gains_;
  double integral_z_ = 0.0;
};

}  // namespace osprey::px4_emulator
