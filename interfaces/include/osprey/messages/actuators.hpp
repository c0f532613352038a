// Actuator commands: rotors and arm joints. Controls follow the paper (§II):
// u = (rotor speeds squared ..., joint torques ...).
#pragma once

#include <string_view>
#include <vector>

#include "osprey/time.hpp"

namespace osprey::msg {

/// Rotor speed commands, squared: Omega_i^2 [(rad/s)^2], one per rotor in the model's rotor order
/// (the rotor YAML's `rotors:` list). The driver saturates to the rotors' speed limits.
struct RotorCommand {
  static constexpr std::string_view kTypeName = "osprey.msg.RotorCommand";
  Time stamp = 0;
  std::vector<double> speeds_squared;

  template <class Self, class V>
  static void fields(Self& m, V&& v) {
    v("speeds_squared", m.speeds_squared);
  }
};

/// Arm joint commands in the model's joint order (the URDF's actuated joints, root to tip).
/// mode 0 (position): the servos track `position` [rad] with `velocity` [rad/s] as the rate
/// reference and `torque` [N m] as feed-forward (may be empty = zero); mode 1 (torque): `torque`
/// is applied directly (servo PID bypassed; still limited by the servo's torque limit).
struct JointCommand {
  static constexpr std::string_view kTypeName = "osprey.msg.JointCommand";
  static constexpr int kPosition = 0;
  static constexpr int kTorque = 1;
  Time stamp = 0;
  int mode = kPosition;
  std::vector<double> position;
  std::vector<double> velocity;
  std::vector<double> torque;

  template <class Self, class V>
  static void fields(Self& m, V&& v) {
    v("mode", m.mode);
    v("position", m.position);
    v("velocity", m.velocity);
    v("torque", m.torque);
  }
};

}  // namespace osprey::msg
