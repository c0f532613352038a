// Mission progress, and commands to a mission.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string_view>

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

  template <class Self, class V>
  static void fields(Self& m, V&& v) {
    v("phase", m.phase);
    v("phase_time_s", m.phase_time_s);
    v("tip_error_m", m.tip_error_m);
    v("tilt_deg", m.tilt_deg);
    v("tip", m.tip);
    v("object", m.object);
    v("holding", m.holding);
    v("aborted", m.aborted);
  }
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

  template <class Self, class V>
  static void fields(Self& m, V&& v) {
    v("command", m.command);
  }
};

}  // namespace osprey::msg
