// An attitude-and-thrust setpoint for an autopilot's own attitude and rate loops (PX4 offboard:
// SET_ATTITUDE_TARGET), in osprey's frames; the conversion to PX4's is
// osprey/geometry/px4_frames.hpp (docs/frames.md).
#pragma once

#include <Eigen/Core>
#include <string_view>

#include "osprey/fields.hpp"
#include "osprey/time.hpp"

namespace osprey::msg {

/// Desired attitude, body rates and collective thrust of the vehicle's base link.
///
/// The named PX4 message (vehicle_attitude_setpoint) carries the same content; the frames here are
/// osprey's: world ENU (z up), body the model's base link (x forward, y left, z up).
struct VehicleAttitudeSetpoint {
  static constexpr std::string_view kTypeName = "osprey.msg.VehicleAttitudeSetpoint";
  Time stamp = 0;
  /// Desired attitude as a unit quaternion (w, x, y, z): rotates base link coordinates into world
  /// coordinates, as msg::Pose and the state's quaternion.
  Eigen::Vector4d orientation = Eigen::Vector4d(1.0, 0.0, 0.0, 0.0);
  /// Desired angular velocity of the base link in base link axes [rad/s] (feed-forward).
  Eigen::Vector3d body_rates = Eigen::Vector3d::Zero();
  /// Collective thrust normalised through the vehicle's thrust curve (the model YAML's
  /// thrust_curve.thr_mdl_fac and rotor maxima, osprey/multibody/thrust_curve.hpp), in [0, 1]:
  /// SET_ATTITUDE_TARGET.thrust.
  double thrust = 0.0;
  /// The same collective thrust along the base link z axis [N].
  double thrust_n = 0.0;

  OSPREY_FIELDS(orientation, body_rates, thrust, thrust_n)
};

}  // namespace osprey::msg
