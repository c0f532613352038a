// Gripper command and state.
#pragma once

#include <string_view>

#include "osprey/fields.hpp"
#include "osprey/time.hpp"

namespace osprey::msg {

/// Open or close the gripper. A gripper keeps following the last command it received.
struct GripperCommand {
  static constexpr std::string_view kTypeName = "osprey.msg.GripperCommand";
  Time stamp = 0;
  bool close = false;  ///< true: close (grasp); false: open (release)

  OSPREY_FIELDS(close)
};

/// What the gripper is doing. `held` is the only statement that an object is in the gripper:
/// publishers set it only when the object is actually attached to the gripper and at the
/// gripper's tip, never from the command alone.
struct GripperState {
  static constexpr std::string_view kTypeName = "osprey.msg.GripperState";
  Time stamp = 0;
  bool closed = false;   ///< fully closed (opening == 0)
  bool held = false;     ///< an object is grasped and moves with the gripper
  double opening = 1.0;  ///< fraction of the full stroke: 1 fully open, 0 closed

  OSPREY_FIELDS(closed, held, opening)
};

}  // namespace osprey::msg
