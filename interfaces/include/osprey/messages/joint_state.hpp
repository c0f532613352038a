// Measured state of the arm joints.
#pragma once

#include <Eigen/Core>
#include <string_view>

#include "osprey/fields.hpp"
#include "osprey/time.hpp"

namespace osprey::msg {

/// Positions, velocities and actuator torques of every arm joint, in the order of the model's
/// joint vector r (depth-first over the URDF tree; the same order as msg::JointCommand).
/// `stamp` is the measurement time.
struct JointState {
  static constexpr std::string_view kTypeName = "osprey.msg.JointState";
  Time stamp = 0;
  /// r [rad] (revolute) or [m] (prismatic).
  Eigen::VectorXd position;
  /// r_dot [rad/s] or [m/s].
  Eigen::VectorXd velocity;
  /// Torque [N m] (force [N]) the joint actuator applied, after its limit.
  Eigen::VectorXd torque;

  OSPREY_FIELDS(position, velocity, torque)
};

}  // namespace osprey::msg
