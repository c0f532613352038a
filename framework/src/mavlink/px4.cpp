#include "osprey/mavlink/px4.hpp"

#include <cstdio>

namespace osprey::mavlink::px4 {
namespace {

std::string unknown(const char* what, unsigned value) { return std::string(what) + " " + std::to_string(value); }

}  // namespace

std::string mode_name(std::uint32_t custom) {
  switch (main_mode(custom)) {
    case MainMode::Manual: return "MANUAL";
    case MainMode::Altctl: return "ALTCTL";
    case MainMode::Posctl: return "POSCTL";
    case MainMode::Acro: return "ACRO";
    case MainMode::Offboard: return "OFFBOARD";
    case MainMode::Stabilized: return "STABILIZED";
    case MainMode::Rattitude: return "RATTITUDE";
    case MainMode::Auto:
      switch (sub_mode(custom)) {
        case AutoSubMode::Ready: return "AUTO.READY";
        case AutoSubMode::Takeoff: return "AUTO.TAKEOFF";
        case AutoSubMode::Loiter: return "AUTO.LOITER";
        case AutoSubMode::Mission: return "AUTO.MISSION";
        case AutoSubMode::Rtl: return "AUTO.RTL";
        case AutoSubMode::Land: return "AUTO.LAND";
        case AutoSubMode::FollowTarget: return "AUTO.FOLLOW_TARGET";
        case AutoSubMode::Precland: return "AUTO.PRECLAND";
        case AutoSubMode::None: break;
      }
      return "AUTO";
  }
  char text[32];
  std::snprintf(text, sizeof text, "mode 0x%08x", static_cast<unsigned>(custom));
  return text;
}

std::string result_name(std::uint8_t result) {
  switch (static_cast<Result>(result)) {
    case Result::Accepted: return "ACCEPTED";
    case Result::TemporarilyRejected: return "TEMPORARILY_REJECTED";
    case Result::Denied: return "DENIED";
    case Result::Unsupported: return "UNSUPPORTED";
    case Result::Failed: return "FAILED";
    case Result::InProgress: return "IN_PROGRESS";
    case Result::Cancelled: return "CANCELLED";
  }
  return unknown("result", result);
}

std::string system_state_name(std::uint8_t state) {
  switch (static_cast<SystemState>(state)) {
    case SystemState::Uninit: return "UNINIT";
    case SystemState::Boot: return "BOOT";
    case SystemState::Calibrating: return "CALIBRATING";
    case SystemState::Standby: return "STANDBY";
    case SystemState::Active: return "ACTIVE";
    case SystemState::Critical: return "CRITICAL";
    case SystemState::Emergency: return "EMERGENCY";
    case SystemState::Poweroff: return "POWEROFF";
    case SystemState::FlightTermination: return "FLIGHT_TERMINATION";
  }
  return unknown("state", state);
}

std::string landed_state_name(std::uint8_t state) {
  switch (static_cast<LandedState>(state)) {
    case LandedState::Undefined: return "UNDEFINED";
    case LandedState::OnGround: return "ON_GROUND";
    case LandedState::InAir: return "IN_AIR";
    case LandedState::Takeoff: return "TAKEOFF";
    case LandedState::Landing: return "LANDING";
  }
  return unknown("landed state", state);
}

}  // namespace osprey::mavlink::px4
