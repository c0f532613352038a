// Mission progress, and commands to a mission.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string_view>

#include "osprey/fields.hpp"
#include "osprey/time.hpp"

namespace osprey::msg {

/// A mission's phase and its live checks. phase numbers are the mission plugin's (its README lists
/// them); `aborted` is set once the mission has given up and holds a safe hover.
struct MissionStatus {
  static constexpr std::string_view kTypeName = "osprey.msg.MissionStatus";
  Time stamp = 0;
  int phase = 0;
  double phase_time_s = 0.0;                         ///< time since the phase began
  double tip_error_m = 0.0;                          ///< |tip - current target| (grasp point while approaching)
  double tilt_deg = 0.0;                             ///< angle between the base z axis and the world z axis
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();     ///< gripper tip position (from the state) [m]
  Eigen::Vector3d object = Eigen::Vector3d::Zero();  ///< object position as the mission sees it [m]
  bool holding = false;                              ///< the gripper reports the object held
  bool aborted = false;

  OSPREY_FIELDS(phase, phase_time_s, tip_error_m, tilt_deg, tip, object, holding, aborted)
};

/// A command to a mission and to the vehicle's failsafe: kResume after an on-board hold (`osprey
/// mission resume`, and the mission to the failsafe), kFinished when the mission has ended (the
/// vehicle's process may end its run).
struct MissionCommand {
  static constexpr std::string_view kTypeName = "osprey.msg.MissionCommand";
  static constexpr int kResume = 1;
  static constexpr int kFinished = 2;
  Time stamp = 0;
  int command = kResume;

  OSPREY_FIELDS(command)
};

}  // namespace osprey::msg
