// The `servos` parameter of the dynamixel driver and of its emulator: which servo (bus id, model)
// drives which joint of the model's URDF (or the gripper), and how its angle maps to the joint's.
// One parser for both, so that the software-in-the-loop graph and the flight graph read the same
// YAML the same way:
//
//   servos:
//     shoulder: {id: 1, model: xm430-w350, joint: joint_1, zero_offset: 0.0, direction: 1, limits: [1.4, 2.8]}
//     elbow:    {id: 2, model: xm430-w350, joint: joint_2, direction: -1}
//     gripper:  {id: 3, model: xm430-w350, joint: gripper, open: 0.6, closed: -0.3, grip_current: 0.4}
//
// joint = servo direction * servo angle + zero_offset; the servo angle is 0 at tick 2048.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "osprey/multibody/model.hpp"
#include "osprey/value.hpp"

namespace osprey::dynamixel {

struct ServoConfig {
  std::string name;     ///< the key in `servos` (for messages)
  std::uint8_t id = 1;  ///< bus id, 0..252
  std::uint16_t model_number = 0;
  std::string model;                ///< "xm430-w350"
  std::string joint;                ///< a URDF joint, or "gripper"
  int joint_index = -1;             ///< in the model's joint vector r; -1 for the gripper
  double zero_offset = 0.0;         ///< the joint's angle at servo angle 0 [rad]
  int direction = 1;                ///< +1 or -1
  double lower = 0.0, upper = 0.0;  ///< joint limits [rad]: the URDF's, or tighter ones given
  // The gripper servo (joint: gripper): joint-space angles, and the current it grips with.
  double open = 0.0, closed = 0.0;
  double grip_current = 0.0;  ///< [A]: Goal Current in current-based position mode

  bool gripper() const { return joint_index < 0; }
  /// The servo's angle [rad] for joint angle `q`, and back.
  double servo_angle(double q) const { return direction * (q - zero_offset); }
  double joint_angle(double servo) const { return direction * servo + zero_offset; }
};

/// The servos of parameter value `servos` (a map, name -> servo) for `model`, sorted by id. Every
/// joint of the model must have exactly one servo; at most one gripper. Throws InputError at the
/// offending field: an id out of range or used twice, an unknown model or joint (with the joints
/// the URDF has), a direction not +-1, limits outside the URDF's, a gripper without open/closed.
std::vector<ServoConfig> parse_servo_config(const Value& servos, const multibody::Model& model,
                                            const std::string& model_file);

}  // namespace osprey::dynamixel
