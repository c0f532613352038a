// Actuator commands and states of an aerial manipulator: rotors and arm joints.
//
// Together they carry the paper's controls u = (rotor speeds squared ..., joint torques ...)
// (§II): RotorCommand::speeds_squared is the first block, JointCommand::torque in torque mode the
// second. Rotors are in the order of the model YAML's `rotors` list, joints in the order of the
// model's joint vector r (depth-first over the URDF tree), so a vector of a dynamics model's
// controls splits into the two messages without reordering. Sizes are the model's: any rotor
// count, any number of arm joints.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string_view>

#include "osprey/fields.hpp"
#include "osprey/time.hpp"

namespace osprey::msg {

/// Commanded rotor speeds, squared, as in the paper's u.
struct RotorCommand {
  static constexpr std::string_view kTypeName = "osprey.msg.RotorCommand";
  Time stamp = 0;
  /// Omega_i^2 [(rad/s)^2], one per rotor. Drivers clamp the speed sqrt(max(0, value)) into the
  /// rotor's [min_speed, max_speed]; a non-finite value is an error.
  Eigen::VectorXd speeds_squared;

  OSPREY_FIELDS(speeds_squared)
};

/// Measured (or simulated) rotor speeds, e.g. from ESC telemetry.
struct RotorState {
  static constexpr std::string_view kTypeName = "osprey.msg.RotorState";
  Time stamp = 0;
  /// Omega_i [rad/s], >= 0, one per rotor, in the order of RotorCommand.
  Eigen::VectorXd speeds;

  OSPREY_FIELDS(speeds)
};

/// How a joint actuator (servo) uses a JointCommand.
enum class JointControlMode : std::int32_t {
  /// The servo's own feedback loop tracks `position` (and `velocity`, if given); `torque`, if
  /// given, is added as a feedforward. The applied torque is limited to the joint's torque limit.
  kPosition = 0,
  /// `torque` is applied directly (limited to the joint's torque limit); position and velocity
  /// are ignored. This is the paper's joint block of u.
  kTorque = 1,
};

/// Command for every arm joint at once.
struct JointCommand {
  static constexpr std::string_view kTypeName = "osprey.msg.JointCommand";
  Time stamp = 0;
  JointControlMode mode = JointControlMode::kPosition;
  /// Position references r [rad] (revolute) or [m] (prismatic); size n in position mode.
  Eigen::VectorXd position;
  /// Velocity references r_dot [rad/s] or [m/s]; size n, or empty for zero.
  Eigen::VectorXd velocity;
  /// Joint torques [N m] (forces [N] for prismatic joints); size n in torque mode; in position
  /// mode size n (feedforward) or empty for none.
  Eigen::VectorXd torque;

  OSPREY_FIELDS(mode, position, velocity, torque)
};

}  // namespace osprey::msg
