// Rigid-body pose messages (motion capture, object poses).
#pragma once

#include <array>
#include <string_view>

#include "osprey/time.hpp"

namespace osprey::msg {

/// Pose of a body frame in the world frame (z up): position [m] and orientation as a unit
/// quaternion (w, x, y, z) rotating body vectors into the world. `stamp` is the time the pose was
/// valid (measurement time, before any transport latency), on the executor's clock.
struct Pose {
  static constexpr std::string_view kTypeName = "osprey.msg.Pose";
  Time stamp = 0;
  std::array<double, 3> position{0.0, 0.0, 0.0};
  std::array<double, 4> orientation{1.0, 0.0, 0.0, 0.0};
  /// False when the source lost the body (occlusion, out of view): position/orientation are then
  /// the last known values and must not be fused.
  bool valid = true;

  template <class Self, class V>
  static void fields(Self& m, V&& v) {
    v("position", m.position);
    v("orientation", m.orientation);
    v("valid", m.valid);
  }
};

}  // namespace osprey::msg
