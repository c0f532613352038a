// Gripper command and state.
#pragma once

#include <string_view>

#include "osprey/time.hpp"

namespace osprey::msg {

/// close = true closes the gripper, false opens it.
struct GripperCommand {
  static constexpr std::string_view kTypeName = "osprey.msg.GripperCommand";
  Time stamp = 0;
  bool close = false;

  template <class Self, class V>
  static void fields(Self& m, V&& v) {
    v("close", m.close);
  }
};

/// closed: the gripper is (commanded and) closed. held: an object is physically held (a driver
/// must never report held without the object actually at the gripper). opening: finger opening
/// in [0, 1] (1 = fully open).
struct GripperState {
  static constexpr std::string_view kTypeName = "osprey.msg.GripperState";
  Time stamp = 0;
  bool closed = false;
  bool held = false;
  double opening = 1.0;

  template <class Self, class V>
  static void fields(Self& m, V&& v) {
    v("closed", m.closed);
    v("held", m.held);
    v("opening", m.opening);
  }
};

}  // namespace osprey::msg
