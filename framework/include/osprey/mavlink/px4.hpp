// The numbers a companion computer and an autopilot exchange about PX4's state and commands:
// MAVLink common-dialect enums (MAV_TYPE, MAV_MODE_FLAG, MAV_STATE, MAV_CMD, MAV_RESULT, ...) and
// PX4's custom modes (HEARTBEAT.custom_mode: main mode in bits 16..23, sub mode in bits 24..31;
// PX4-Autopilot src/modules/commander/px4_custom_mode.h). Facts from the definitions, shared by
// the px4 driver, the autopilot emulator and `osprey px4`. Names and values only, no behaviour
// beyond packing and naming.
#pragma once

#include <cstdint>
#include <string>

namespace osprey::mavlink::px4 {

// MAV_TYPE, MAV_AUTOPILOT, MAV_COMPONENT
inline constexpr std::uint8_t kTypeQuadrotor = 2, kTypeGcs = 6, kTypeOnboardController = 18;
inline constexpr std::uint8_t kAutopilotGeneric = 0, kAutopilotInvalid = 8, kAutopilotPx4 = 12;
inline constexpr std::uint8_t kCompAutopilot = 1, kCompOnboardComputer = 191;

// MAV_MODE_FLAG (HEARTBEAT.base_mode)
inline constexpr std::uint8_t kModeFlagCustomModeEnabled = 1, kModeFlagStabilize = 16, kModeFlagGuided = 8,
                              kModeFlagAuto = 4, kModeFlagManualInput = 64, kModeFlagSafetyArmed = 128;

// MAV_STATE (HEARTBEAT.system_status)
enum class SystemState : std::uint8_t {
  Uninit = 0,
  Boot = 1,
  Calibrating = 2,
  Standby = 3,
  Active = 4,
  Critical = 5,
  Emergency = 6,
  Poweroff = 7,
  FlightTermination = 8,
};

// MAV_CMD used here
inline constexpr std::uint16_t kCmdNavLand = 21, kCmdDoSetMode = 176, kCmdComponentArmDisarm = 400,
                               kCmdSetMessageInterval = 511, kCmdRequestMessage = 512;
/// COMMAND_LONG 400 param2 that forces arming or disarming (PX4).
inline constexpr float kForceArmMagic = 21196.0f;

// MAV_RESULT (COMMAND_ACK.result)
enum class Result : std::uint8_t {
  Accepted = 0,
  TemporarilyRejected = 1,
  Denied = 2,
  Unsupported = 3,
  Failed = 4,
  InProgress = 5,
  Cancelled = 6,
};

// MAV_LANDED_STATE (EXTENDED_SYS_STATE.landed_state)
enum class LandedState : std::uint8_t { Undefined = 0, OnGround = 1, InAir = 2, Takeoff = 3, Landing = 4 };

// MAV_SEVERITY (STATUSTEXT.severity)
enum class Severity : std::uint8_t {
  Emergency = 0,
  Alert = 1,
  Critical = 2,
  Error = 3,
  Warning = 4,
  Notice = 5,
  Info = 6,
  Debug = 7,
};

// MAV_FRAME and MAV_ESTIMATOR_TYPE (ODOMETRY)
inline constexpr std::uint8_t kFrameLocalNed = 1, kFrameBodyFrd = 12, kFrameLocalFrd = 20;
inline constexpr std::uint8_t kEstimatorMocap = 6;

// ATTITUDE_TARGET_TYPEMASK (SET_ATTITUDE_TARGET.type_mask)
inline constexpr std::uint8_t kIgnoreBodyRollRate = 1, kIgnoreBodyPitchRate = 2, kIgnoreBodyYawRate = 4,
                              kThrustBodySet = 32, kIgnoreThrottle = 64, kIgnoreAttitude = 128;

/// PX4's main modes (px4_custom_mode.h).
enum class MainMode : std::uint8_t {
  Manual = 1,
  Altctl = 2,
  Posctl = 3,
  Auto = 4,
  Acro = 5,
  Offboard = 6,
  Stabilized = 7,
  Rattitude = 8,
};

/// PX4's sub modes of Auto.
enum class AutoSubMode : std::uint8_t {
  None = 0,
  Ready = 1,
  Takeoff = 2,
  Loiter = 3,
  Mission = 4,
  Rtl = 5,
  Land = 6,
  FollowTarget = 8,
  Precland = 9,
};

/// HEARTBEAT.custom_mode of a PX4 mode.
constexpr std::uint32_t custom_mode(MainMode main, AutoSubMode sub = AutoSubMode::None) {
  return (static_cast<std::uint32_t>(main) << 16) | (static_cast<std::uint32_t>(sub) << 24);
}
constexpr MainMode main_mode(std::uint32_t custom) { return static_cast<MainMode>((custom >> 16) & 0xFF); }
constexpr AutoSubMode sub_mode(std::uint32_t custom) { return static_cast<AutoSubMode>((custom >> 24) & 0xFF); }

/// "OFFBOARD", "AUTO.LOITER", "AUTO.LAND", "POSCTL", ... ("mode 0x00090000" for an unknown one).
std::string mode_name(std::uint32_t custom_mode);
/// "ACCEPTED", "TEMPORARILY_REJECTED", "DENIED", ... ("result 42" for an unknown one).
std::string result_name(std::uint8_t result);
/// "STANDBY", "ACTIVE", ... ("state 42").
std::string system_state_name(std::uint8_t state);
/// "ON_GROUND", "IN_AIR", ... ("landed state 42").
std::string landed_state_name(std::uint8_t state);

}  // namespace osprey::mavlink::px4
