// Inertial measurement unit sample: gyroscope and accelerometer.
#pragma once

#include <Eigen/Core>
#include <string_view>

#include "osprey/fields.hpp"
#include "osprey/time.hpp"

namespace osprey::msg {

/// One IMU sample, both vectors in the IMU frame (for osprey's vehicles: the base link frame,
/// x forward, z up through the rotor plane).
///
/// `stamp` is the sample time on the executor's clock. Measured values include the sensor's
/// noise and bias; a truth output of the same type would carry neither.
struct Imu {
  static constexpr std::string_view kTypeName = "osprey.msg.Imu";
  Time stamp = 0;
  /// Angular velocity of the IMU frame relative to the world, in IMU axes [rad/s] (the omega of
  /// the paper's body-fixed twist V = (omega, nu)).
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
  /// Specific force a - g in IMU axes [m/s^2]: what an accelerometer reads. At rest and level it
  /// is (0, 0, +9.81); in free fall it is zero.
  Eigen::Vector3d linear_acceleration = Eigen::Vector3d::Zero();

  OSPREY_FIELDS(angular_velocity, linear_acceleration)
};

}  // namespace osprey::msg
