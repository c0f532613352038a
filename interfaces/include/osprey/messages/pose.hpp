// Pose of a rigid frame in the world frame (motion capture, object poses, references).
#pragma once

#include <Eigen/Core>
#include <string_view>

#include "osprey/fields.hpp"
#include "osprey/time.hpp"

namespace osprey::msg {

/// Pose of one frame in the world frame (z up, gravity -z).
///
/// `stamp` is the time the pose was valid (the measurement time on the executor's clock), not
/// the time it was published: a sensor with latency publishes it later than `stamp`. Which frame
/// it describes is fixed by the publishing port (e.g. the base link frame for a vehicle's motion
/// capture, the object's body frame for an object pose); the port's documentation says so.
struct Pose {
  static constexpr std::string_view kTypeName = "osprey.msg.Pose";
  Time stamp = 0;
  /// Origin of the frame in world coordinates [m].
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  /// Orientation as a unit quaternion (w, x, y, z): rotates frame coordinates into world
  /// coordinates. Publishers normalize it and keep w >= 0.
  Eigen::Vector4d orientation = Eigen::Vector4d(1.0, 0.0, 0.0, 0.0);

  OSPREY_FIELDS(position, orientation)
};

}  // namespace osprey::msg
