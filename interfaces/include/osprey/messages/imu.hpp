// Inertial measurement unit.
#pragma once

#include <array>
#include <string_view>

#include "osprey/time.hpp"

namespace osprey::msg {

/// One IMU sample in the IMU's body frame (aligned with the base link frame): angular velocity
/// [rad/s] and specific force (acceleration minus gravity, what an accelerometer measures; at rest
/// level it reads (0, 0, +9.81)) [m/s^2].
struct Imu {
  static constexpr std::string_view kTypeName = "osprey.msg.Imu";
  Time stamp = 0;
  std::array<double, 3> angular_velocity{0.0, 0.0, 0.0};
  std::array<double, 3> specific_force{0.0, 0.0, 0.0};

  template <class Self, class V>
  static void fields(Self& m, V&& v) {
    v("angular_velocity", m.angular_velocity);
    v("specific_force", m.specific_force);
  }
};

}  // namespace osprey::msg
