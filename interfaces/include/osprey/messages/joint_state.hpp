// Measured joint states of the arm.
#pragma once

#include <string_view>
#include <vector>

#include "osprey/time.hpp"

namespace osprey::msg {

/// Joint positions [rad], velocities [rad/s] and applied torques [N m] in the model's joint order.
struct JointState {
  static constexpr std::string_view kTypeName = "osprey.msg.JointState";
  Time stamp = 0;
  std::vector<double> position;
  std::vector<double> velocity;
  std::vector<double> effort;

  template <class Self, class V>
  static void fields(Self& m, V&& v) {
    v("position", m.position);
    v("velocity", m.velocity);
    v("effort", m.effort);
  }
};

}  // namespace osprey::msg
