// An autopilot's state as a companion computer sees it over MAVLink (the px4 driver,
// plugins/px4/README.md), the commands a graph gives it, and the vehicle's battery.
#pragma once

#include <cstdint>
#include <limits>
#include <string_view>

#include "osprey/fields.hpp"
#include "osprey/time.hpp"

namespace osprey::msg {

/// The autopilot's link, mode and arming, the driver's offboard engagement and its last command.
/// Mode and state numbers are MAVLink's and PX4's (osprey/mavlink/px4.hpp names them).
struct VehicleStatus {
  static constexpr std::string_view kTypeName = "osprey.msg.VehicleStatus";
  // engage_state: the driver's offboard state machine (plugins/px4/README.md).
  static constexpr int kIdle = 0;         ///< not asked to engage (or landed / disarmed since)
  static constexpr int kStreaming = 1;    ///< asked; setpoints stream, not yet for long enough
  static constexpr int kSettingMode = 2;  ///< DO_SET_MODE OFFBOARD sent, waiting for ACK and HEARTBEAT
  static constexpr int kArming = 3;       ///< ARM sent, waiting for ACK and HEARTBEAT
  static constexpr int kEngaged = 4;      ///< armed in OFFBOARD: the setpoints fly the vehicle
  static constexpr int kFailed = 5;       ///< a command was refused or timed out (last_result says which)
  static constexpr int kDisengaged = 6;  ///< was engaged; the autopilot left OFFBOARD or disarmed, or the link was lost
  /// last_result when a command timed out after its retries (no COMMAND_ACK): not a MAV_RESULT.
  static constexpr int kResultTimeout = -1;

  Time stamp = 0;
  bool connected = false;             ///< an autopilot HEARTBEAT within the heartbeat timeout
  bool armed = false;                 ///< HEARTBEAT base_mode SAFETY_ARMED
  bool offboard = false;              ///< PX4 main mode OFFBOARD
  std::int64_t custom_mode = 0;       ///< HEARTBEAT.custom_mode (PX4: main mode << 16 | sub mode << 24)
  int system_status = 0;              ///< MAV_STATE
  int landed_state = 0;               ///< MAV_LANDED_STATE (EXTENDED_SYS_STATE), 0 unknown
  int engage_state = kIdle;           ///< kIdle .. kDisengaged
  int last_command = 0;               ///< MAV_CMD of the last command that completed, 0 none
  int last_result = 0;                ///< its MAV_RESULT, or kResultTimeout
  std::int64_t commands_refused = 0;  ///< refused or timed-out commands since activation
  std::int64_t link_losses = 0;       ///< heartbeat timeouts since activation
  bool clock_synced = false;          ///< a TIMESYNC offset estimate exists
  double clock_offset_s = 0.0;        ///< autopilot clock - osprey clock [s] (TIMESYNC, min-RTT filter)
  double heartbeat_age_s = -1.0;      ///< time since the last autopilot HEARTBEAT, -1 never

  OSPREY_FIELDS(connected, armed, offboard, custom_mode, system_status, landed_state, engage_state, last_command,
                last_result, commands_refused, link_losses, clock_synced, clock_offset_s, heartbeat_age_s)
};

/// A command to an autopilot driver.
struct VehicleCommand {
  static constexpr std::string_view kTypeName = "osprey.msg.VehicleCommand";
  static constexpr int kEngage = 1;  ///< OFFBOARD then ARM, once the setpoints have streamed > 1 s
  static constexpr int kArm = 2;     ///< ARM only
  static constexpr int kDisarm = 3;  ///< DISARM (PX4 refuses in the air unless forced)
  static constexpr int kLand = 4;    ///< NAV_LAND: the autopilot lands on its own estimate
  static constexpr int kHold = 5;    ///< AUTO.LOITER: the autopilot holds where it is on its own estimate
  Time stamp = 0;
  int command = kEngage;

  OSPREY_FIELDS(command)
};

/// The main battery: what SYS_STATUS and BATTERY_STATUS report. NaN: unknown.
struct VehicleBattery {
  static constexpr std::string_view kTypeName = "osprey.msg.VehicleBattery";
  Time stamp = 0;
  double voltage_v = std::numeric_limits<double>::quiet_NaN();
  double current_a = std::numeric_limits<double>::quiet_NaN();
  double remaining = std::numeric_limits<double>::quiet_NaN();     ///< state of charge, 0..1
  double consumed_mah = std::numeric_limits<double>::quiet_NaN();  ///< charge drawn since boot [mAh]

  OSPREY_FIELDS(voltage_v, current_a, remaining, consumed_mah)
};

}  // namespace osprey::msg
