// The XM430 control table and its units (ROBOTIS e-Manual, XM430-W350 / -W210), and the one place
// where servo ticks become radians (DESIGN.md "Devices": one conversion per device, tested both ways).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>

namespace osprey::dynamixel::xm430 {

// EEPROM (writable with torque off only).
inline constexpr std::uint16_t kModelNumber = 0;  // 2 bytes
inline constexpr std::uint16_t kFirmwareVersion = 6;
inline constexpr std::uint16_t kId = 7;
inline constexpr std::uint16_t kBaudRate = 8;
inline constexpr std::uint16_t kReturnDelayTime = 9;
inline constexpr std::uint16_t kDriveMode = 10;
inline constexpr std::uint16_t kOperatingMode = 11;
inline constexpr std::uint16_t kHomingOffset = 20;  // 4
inline constexpr std::uint16_t kTemperatureLimit = 31;
inline constexpr std::uint16_t kMaxVoltageLimit = 32;   // 2
inline constexpr std::uint16_t kMinVoltageLimit = 34;   // 2
inline constexpr std::uint16_t kCurrentLimit = 38;      // 2
inline constexpr std::uint16_t kVelocityLimit = 44;     // 4
inline constexpr std::uint16_t kMaxPositionLimit = 48;  // 4
inline constexpr std::uint16_t kMinPositionLimit = 52;  // 4
inline constexpr std::uint16_t kShutdown = 63;
// RAM.
inline constexpr std::uint16_t kTorqueEnable = 64;
inline constexpr std::uint16_t kLed = 65;
inline constexpr std::uint16_t kStatusReturnLevel = 68;
inline constexpr std::uint16_t kHardwareErrorStatus = 70;
inline constexpr std::uint16_t kGoalCurrent = 102;          // 2, signed
inline constexpr std::uint16_t kGoalVelocity = 104;         // 4
inline constexpr std::uint16_t kProfileAcceleration = 108;  // 4
inline constexpr std::uint16_t kProfileVelocity = 112;      // 4
inline constexpr std::uint16_t kGoalPosition = 116;         // 4
inline constexpr std::uint16_t kRealtimeTick = 120;         // 2
inline constexpr std::uint16_t kMoving = 122;
inline constexpr std::uint16_t kPresentCurrent = 126;       // 2, signed
inline constexpr std::uint16_t kPresentVelocity = 128;      // 4, signed
inline constexpr std::uint16_t kPresentPosition = 132;      // 4, signed
inline constexpr std::uint16_t kPresentInputVoltage = 144;  // 2
inline constexpr std::uint16_t kPresentTemperature = 146;
inline constexpr std::uint16_t kControlTableSize = 147;  ///< through Present Temperature (no indirect area)

/// Present Current, Velocity and Position in one read: 126..135.
inline constexpr std::uint16_t kPresentBlock = kPresentCurrent;
inline constexpr std::uint16_t kPresentBlockLength = 10;

// Model numbers (address 0).
inline constexpr std::uint16_t kModelW350 = 1020;
inline constexpr std::uint16_t kModelW210 = 1030;

// Operating Mode (address 11).
inline constexpr std::uint8_t kModeCurrent = 0;
inline constexpr std::uint8_t kModeVelocity = 1;
inline constexpr std::uint8_t kModePosition = 3;
inline constexpr std::uint8_t kModeExtendedPosition = 4;
inline constexpr std::uint8_t kModeCurrentBasedPosition = 5;
inline constexpr std::uint8_t kModePwm = 16;

// Hardware Error Status bits (address 70).
inline constexpr std::uint8_t kHwInputVoltage = 0x01;
inline constexpr std::uint8_t kHwOverheating = 0x04;
inline constexpr std::uint8_t kHwMotorEncoder = 0x08;
inline constexpr std::uint8_t kHwElectricalShock = 0x10;
inline constexpr std::uint8_t kHwOverload = 0x20;

/// "overload", "overheating, input voltage", ... for a Hardware Error Status byte; "none" for 0.
inline std::string hardware_error_text(std::uint8_t bits) {
  std::string out;
  const auto add = [&](std::uint8_t bit, const char* name) {
    if (bits & bit) out += (out.empty() ? "" : ", ") + std::string(name);
  };
  add(kHwOverload, "overload");
  add(kHwOverheating, "overheating");
  add(kHwInputVoltage, "input voltage");
  add(kHwElectricalShock, "electrical shock");
  add(kHwMotorEncoder, "motor encoder");
  return out.empty() ? "none" : out;
}

/// The model number of a model name of the config ("xm430-w350"), or nothing.
inline std::optional<std::uint16_t> model_number(std::string_view name) {
  if (name == "xm430-w350") return kModelW350;
  if (name == "xm430-w210") return kModelW210;
  return std::nullopt;
}
inline std::string model_name(std::uint16_t number) {
  if (number == kModelW350) return "XM430-W350";
  if (number == kModelW210) return "XM430-W210";
  return "model " + std::to_string(number);
}

// Units. Position: 4096 ticks a turn, 2048 at zero rad (position mode: 0..4095 is -pi..pi).
inline constexpr double kRadPerTick = 2.0 * std::numbers::pi / 4096.0;
inline constexpr std::int32_t kCentreTick = 2048;
inline constexpr std::int32_t kMaxTick = 4095;
/// Velocity: 0.229 rpm per unit.
inline constexpr double kRadPerSecondPerUnit = 0.229 * 2.0 * std::numbers::pi / 60.0;
/// Current: 2.69 mA per unit.
inline constexpr double kAmperePerUnit = 2.69e-3;
/// Current Limit's largest value (about 3.2 A).
inline constexpr int kMaxCurrentUnits = 1193;

/// The servo's angle [rad] from its ticks (before a joint's zero offset and direction).
inline double radians_from_ticks(std::int32_t ticks) { return (ticks - kCentreTick) * kRadPerTick; }
/// The nearest tick of `rad`, not clamped.
inline std::int32_t ticks_from_radians(double rad) {
  return static_cast<std::int32_t>(std::lround(rad / kRadPerTick)) + kCentreTick;
}
inline double rad_per_s_from_units(std::int32_t units) { return units * kRadPerSecondPerUnit; }
inline double amperes_from_units(std::int16_t units) { return units * kAmperePerUnit; }
inline std::int16_t units_from_amperes(double a) {
  return static_cast<std::int16_t>(
      std::lround(std::clamp(a / kAmperePerUnit, -double(kMaxCurrentUnits), double(kMaxCurrentUnits))));
}

}  // namespace osprey::dynamixel::xm430
