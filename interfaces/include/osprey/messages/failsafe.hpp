// The on-board failsafe's state (link_failsafe), for the mission on the ground and the log.
#pragma once

#include <string_view>

#include "osprey/fields.hpp"
#include "osprey/time.hpp"

namespace osprey::msg {

/// What the vehicle's failsafe does with the ground's references: kStartup until the link first
/// comes up, kPass while it passes them through, kHold / kLand after a lost link (a hover in place,
/// or a descent) until a resume command. The ages are -1 before the first heartbeat / reference.
struct FailsafeStatus {
  static constexpr std::string_view kTypeName = "osprey.msg.FailsafeStatus";
  static constexpr int kStartup = 0;
  static constexpr int kPass = 1;
  static constexpr int kHold = 2;
  static constexpr int kLand = 3;
  Time stamp = 0;
  int mode = kStartup;
  double heartbeat_age_s = -1.0;  ///< time since the last heartbeat of a peer [s]
  double reference_age_s = -1.0;  ///< time since the last reference from the ground [s]

  /// The vehicle flies its own failsafe reference (hold or land), not the ground's.
  bool holds() const { return mode == kHold || mode == kLand; }
  /// "startup", "pass", "hold", "land" ("?" for another value).
  static const char* mode_name(int mode) {
    static const char* names[] = {"startup", "pass", "hold", "land"};
    return mode >= kStartup && mode <= kLand ? names[mode] : "?";
  }

  OSPREY_FIELDS(mode, heartbeat_age_s, reference_age_s)
};

}  // namespace osprey::msg
