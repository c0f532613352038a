// The MAVLink messages a companion computer needs (framework/src/mavlink/README.md lists them),
// one struct per message. Ids, CRC_EXTRA bytes, lengths and field layouts are facts taken from the
// MAVLink common dialect definitions (common.xml, minimal.xml); the structs and their wire code are
// written by hand here: Debian packages no MAVLink library, and no code of another project is used.
//
// Each struct holds its fields under their MAVLink names (units and frames as the definitions say:
// NED / FRD, quaternions (w, x, y, z), milliseconds or microseconds of the sender's boot time) and
// lists them with OSPREY_FIELDS in wire order: base fields sorted by type size (largest first, as
// the generator orders them), then extension fields in definition order. kInfo carries the id,
// name, CRC_EXTRA and the payload lengths without and with the extensions. A frame conversion
// (NED/FRD to osprey's world z-up frame) is the driver's job, not the codec's.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "osprey/fields.hpp"

namespace osprey::mavlink {

/// What the codec knows of one message: the 24-bit id, the name, the CRC_EXTRA byte accumulated
/// after the payload, and the payload length of the base fields and with every extension field.
struct MessageInfo {
  std::uint32_t id = 0;
  std::string_view name;
  std::uint8_t crc_extra = 0;
  std::uint8_t base_length = 0;
  std::uint8_t max_length = 0;
};

/// HEARTBEAT (0): presence, vehicle type, autopilot, mode and state. Sent at 1 Hz by every component.
struct Heartbeat {
  static constexpr MessageInfo kInfo{0, "HEARTBEAT", 50, 9, 9};
  std::uint32_t custom_mode = 0;     ///< autopilot-specific (PX4: main mode << 16 | sub mode << 24)
  std::uint8_t type = 0;             ///< MAV_TYPE
  std::uint8_t autopilot = 0;        ///< MAV_AUTOPILOT
  std::uint8_t base_mode = 0;        ///< MAV_MODE_FLAG bits
  std::uint8_t system_status = 0;    ///< MAV_STATE
  std::uint8_t mavlink_version = 3;  ///< the protocol version of the sender (3 for MAVLink 2)
  OSPREY_FIELDS(custom_mode, type, autopilot, base_mode, system_status, mavlink_version)
};

/// SYS_STATUS (1): sensors present / enabled / healthy, load, main battery, link errors.
struct SysStatus {
  static constexpr MessageInfo kInfo{1, "SYS_STATUS", 124, 31, 43};
  std::uint32_t onboard_control_sensors_present = 0;  ///< MAV_SYS_STATUS_SENSOR bits
  std::uint32_t onboard_control_sensors_enabled = 0;
  std::uint32_t onboard_control_sensors_health = 0;
  std::uint16_t load = 0;             ///< [d%] main loop load, 0..1000
  std::uint16_t voltage_battery = 0;  ///< [mV], UINT16_MAX unknown
  std::int16_t current_battery = 0;   ///< [cA], -1 unknown
  std::uint16_t drop_rate_comm = 0;   ///< [c%]
  std::uint16_t errors_comm = 0;
  std::uint16_t errors_count1 = 0;
  std::uint16_t errors_count2 = 0;
  std::uint16_t errors_count3 = 0;
  std::uint16_t errors_count4 = 0;
  std::int8_t battery_remaining = 0;                           ///< [%], -1 unknown
  std::uint32_t onboard_control_sensors_present_extended = 0;  ///< extension
  std::uint32_t onboard_control_sensors_enabled_extended = 0;  ///< extension
  std::uint32_t onboard_control_sensors_health_extended = 0;   ///< extension
  OSPREY_FIELDS(onboard_control_sensors_present, onboard_control_sensors_enabled, onboard_control_sensors_health, load,
                voltage_battery, current_battery, drop_rate_comm, errors_comm, errors_count1, errors_count2,
                errors_count3, errors_count4, battery_remaining, onboard_control_sensors_present_extended,
                onboard_control_sensors_enabled_extended, onboard_control_sensors_health_extended)
};

/// BATTERY_STATUS (147): one battery's cells, current, consumption and state.
struct BatteryStatus {
  static constexpr MessageInfo kInfo{147, "BATTERY_STATUS", 154, 36, 54};
  std::int32_t current_consumed = 0;         ///< [mAh], -1 unknown
  std::int32_t energy_consumed = 0;          ///< [hJ], -1 unknown
  std::int16_t temperature = 0;              ///< [cdegC], INT16_MAX unknown
  std::array<std::uint16_t, 10> voltages{};  ///< [mV] cells 1..10, UINT16_MAX unused
  std::int16_t current_battery = 0;          ///< [cA], -1 unknown
  std::uint8_t id = 0;
  std::uint8_t battery_function = 0;            ///< MAV_BATTERY_FUNCTION
  std::uint8_t type = 0;                        ///< MAV_BATTERY_TYPE
  std::int8_t battery_remaining = 0;            ///< [%], -1 unknown
  std::int32_t time_remaining = 0;              ///< [s] extension, 0 unknown
  std::uint8_t charge_state = 0;                ///< MAV_BATTERY_CHARGE_STATE, extension
  std::array<std::uint16_t, 4> voltages_ext{};  ///< [mV] cells 11..14, extension
  std::uint8_t mode = 0;                        ///< MAV_BATTERY_MODE, extension
  std::uint32_t fault_bitmask = 0;              ///< MAV_BATTERY_FAULT bits, extension
  OSPREY_FIELDS(current_consumed, energy_consumed, temperature, voltages, current_battery, id, battery_function, type,
                battery_remaining, time_remaining, charge_state, voltages_ext, mode, fault_bitmask)
};

/// COMMAND_LONG (76): a MAV_CMD with seven float parameters (arm: 400, set mode: 176, message
/// interval: 511). Answered by COMMAND_ACK.
struct CommandLong {
  static constexpr MessageInfo kInfo{76, "COMMAND_LONG", 152, 33, 33};
  float param1 = 0, param2 = 0, param3 = 0, param4 = 0, param5 = 0, param6 = 0, param7 = 0;
  std::uint16_t command = 0;  ///< MAV_CMD
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint8_t confirmation = 0;  ///< 0 first transmission, then 1, 2, ... for retries
  OSPREY_FIELDS(param1, param2, param3, param4, param5, param6, param7, command, target_system, target_component,
                confirmation)
};

/// COMMAND_ACK (77): the result of a command.
struct CommandAck {
  static constexpr MessageInfo kInfo{77, "COMMAND_ACK", 143, 3, 10};
  std::uint16_t command = 0;          ///< MAV_CMD acknowledged
  std::uint8_t result = 0;            ///< MAV_RESULT
  std::uint8_t progress = 0;          ///< [%] extension (MAV_RESULT_IN_PROGRESS), 255 unknown
  std::int32_t result_param2 = 0;     ///< extension
  std::uint8_t target_system = 0;     ///< extension
  std::uint8_t target_component = 0;  ///< extension
  OSPREY_FIELDS(command, result, progress, result_param2, target_system, target_component)
};

/// SET_MODE (11): base mode and custom mode of a system (PX4 turns it into DO_SET_MODE).
struct SetMode {
  static constexpr MessageInfo kInfo{11, "SET_MODE", 89, 6, 6};
  std::uint32_t custom_mode = 0;
  std::uint8_t target_system = 0;
  std::uint8_t base_mode = 0;  ///< MAV_MODE
  OSPREY_FIELDS(custom_mode, target_system, base_mode)
};

/// SET_ATTITUDE_TARGET (82): attitude (q LOCAL_NED -> BODY_FRD, (w, x, y, z)) and/or body rates
/// [rad/s] with collective thrust (0..1) or thrust_body (FRD, -1..1, THRUST_BODY_SET).
struct SetAttitudeTarget {
  static constexpr MessageInfo kInfo{82, "SET_ATTITUDE_TARGET", 49, 39, 51};
  std::uint32_t time_boot_ms = 0;                                    ///< [ms]
  std::array<float, 4> q{1, 0, 0, 0};                                ///< (w, x, y, z)
  float body_roll_rate = 0, body_pitch_rate = 0, body_yaw_rate = 0;  ///< [rad/s] FRD
  float thrust = 0;                                                  ///< collective, 0..1
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint8_t type_mask = 0;          ///< ATTITUDE_TARGET_TYPEMASK bits (ignore flags)
  std::array<float, 3> thrust_body{};  ///< FRD, -1..1, extension
  OSPREY_FIELDS(time_boot_ms, q, body_roll_rate, body_pitch_rate, body_yaw_rate, thrust, target_system,
                target_component, type_mask, thrust_body)
};

/// ATTITUDE_TARGET (83): the attitude setpoint the autopilot follows (echo of SET_ATTITUDE_TARGET).
struct AttitudeTarget {
  static constexpr MessageInfo kInfo{83, "ATTITUDE_TARGET", 22, 37, 37};
  std::uint32_t time_boot_ms = 0;
  std::array<float, 4> q{1, 0, 0, 0};  ///< (w, x, y, z)
  float body_roll_rate = 0, body_pitch_rate = 0, body_yaw_rate = 0;
  float thrust = 0;
  std::uint8_t type_mask = 0;
  OSPREY_FIELDS(time_boot_ms, q, body_roll_rate, body_pitch_rate, body_yaw_rate, thrust, type_mask)
};

/// ATTITUDE_QUATERNION (31): the vehicle's attitude (q1..q4 = w, x, y, z; NED -> FRD) and rates.
struct AttitudeQuaternion {
  static constexpr MessageInfo kInfo{31, "ATTITUDE_QUATERNION", 246, 32, 48};
  std::uint32_t time_boot_ms = 0;
  float q1 = 1, q2 = 0, q3 = 0, q4 = 0;
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;  ///< [rad/s]
  std::array<float, 4> repr_offset_q{};               ///< extension; zeros: none
  OSPREY_FIELDS(time_boot_ms, q1, q2, q3, q4, rollspeed, pitchspeed, yawspeed, repr_offset_q)
};

/// LOCAL_POSITION_NED (32): position [m] and velocity [m/s] in the local NED frame.
struct LocalPositionNed {
  static constexpr MessageInfo kInfo{32, "LOCAL_POSITION_NED", 185, 28, 28};
  std::uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0;
  OSPREY_FIELDS(time_boot_ms, x, y, z, vx, vy, vz)
};

/// ODOMETRY (331, MAVLink 2 only): pose, twist and covariances (mocap into PX4, or its estimate).
struct Odometry {
  static constexpr MessageInfo kInfo{331, "ODOMETRY", 91, 230, 233};
  std::uint64_t time_usec = 0;                        ///< [us]
  float x = 0, y = 0, z = 0;                          ///< [m] in frame_id
  std::array<float, 4> q{1, 0, 0, 0};                 ///< (w, x, y, z), frame_id -> child_frame_id
  float vx = 0, vy = 0, vz = 0;                       ///< [m/s] in child_frame_id
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;  ///< [rad/s]
  std::array<float, 21> pose_covariance{};            ///< upper triangle row-major; NaN first: unknown
  std::array<float, 21> velocity_covariance{};
  std::uint8_t frame_id = 0;        ///< MAV_FRAME
  std::uint8_t child_frame_id = 0;  ///< MAV_FRAME
  std::uint8_t reset_counter = 0;   ///< extension
  std::uint8_t estimator_type = 0;  ///< MAV_ESTIMATOR_TYPE, extension
  std::int8_t quality = 0;          ///< [%] extension, -1 failed, 0 unknown
  OSPREY_FIELDS(time_usec, x, y, z, q, vx, vy, vz, rollspeed, pitchspeed, yawspeed, pose_covariance,
                velocity_covariance, frame_id, child_frame_id, reset_counter, estimator_type, quality)
};

/// HIGHRES_IMU (105): accelerometer [m/s^2], gyroscope [rad/s], magnetometer [gauss], pressures
/// [hPa], altitude [m] and temperature [degC], FRD body axes.
struct HighresImu {
  static constexpr MessageInfo kInfo{105, "HIGHRES_IMU", 93, 62, 63};
  std::uint64_t time_usec = 0;
  float xacc = 0, yacc = 0, zacc = 0, xgyro = 0, ygyro = 0, zgyro = 0, xmag = 0, ymag = 0, zmag = 0;
  float abs_pressure = 0, diff_pressure = 0, pressure_alt = 0, temperature = 0;
  std::uint16_t fields_updated = 0;  ///< HIGHRES_IMU_UPDATED_FLAGS
  std::uint8_t id = 0;               ///< extension
  OSPREY_FIELDS(time_usec, xacc, yacc, zacc, xgyro, ygyro, zgyro, xmag, ymag, zmag, abs_pressure, diff_pressure,
                pressure_alt, temperature, fields_updated, id)
};

/// TIMESYNC (111): clock synchronisation; tc1 = 0 in a request, the receiver's time [ns] in the reply.
struct Timesync {
  static constexpr MessageInfo kInfo{111, "TIMESYNC", 34, 16, 18};
  std::int64_t tc1 = 0;               ///< [ns]
  std::int64_t ts1 = 0;               ///< [ns]
  std::uint8_t target_system = 0;     ///< extension
  std::uint8_t target_component = 0;  ///< extension
  OSPREY_FIELDS(tc1, ts1, target_system, target_component)
};

/// EXTENDED_SYS_STATE (245): VTOL state and landed state (MAV_LANDED_STATE).
struct ExtendedSysState {
  static constexpr MessageInfo kInfo{245, "EXTENDED_SYS_STATE", 130, 2, 2};
  std::uint8_t vtol_state = 0;
  std::uint8_t landed_state = 0;
  OSPREY_FIELDS(vtol_state, landed_state)
};

/// STATUSTEXT (253): a text of up to 50 characters (NUL-terminated only when shorter), with its
/// MAV_SEVERITY; longer texts come in chunks sharing `id`.
struct Statustext {
  static constexpr MessageInfo kInfo{253, "STATUSTEXT", 83, 51, 54};
  std::uint8_t severity = 0;
  std::array<char, 50> text{};
  std::uint16_t id = 0;        ///< extension
  std::uint8_t chunk_seq = 0;  ///< extension
  OSPREY_FIELDS(severity, text, id, chunk_seq)

  /// `text` up to its first NUL (all 50 characters when there is none).
  std::string_view text_view() const {
    std::size_t n = 0;
    while (n < text.size() && text[n] != '\0') ++n;
    return {text.data(), n};
  }
  /// Sets `text` from `s`: the first 50 characters, the rest NUL.
  void set_text(std::string_view s) {
    text.fill('\0');
    for (std::size_t i = 0; i < s.size() && i < text.size(); ++i) text[i] = s[i];
  }
};

/// MESSAGE_INTERVAL (244): the interval [us] at which a message is streamed (-1 off, 0 default).
struct MessageInterval {
  static constexpr MessageInfo kInfo{244, "MESSAGE_INTERVAL", 95, 6, 6};
  std::int32_t interval_us = 0;
  std::uint16_t message_id = 0;
  OSPREY_FIELDS(interval_us, message_id)
};

/// Calls `f.template operator()<M>()` for every message type above, in the order of the README.
template <class F>
void for_each_message_type(F&& f) {
  f.template operator()<Heartbeat>();
  f.template operator()<SysStatus>();
  f.template operator()<BatteryStatus>();
  f.template operator()<CommandLong>();
  f.template operator()<CommandAck>();
  f.template operator()<SetMode>();
  f.template operator()<SetAttitudeTarget>();
  f.template operator()<AttitudeTarget>();
  f.template operator()<AttitudeQuaternion>();
  f.template operator()<LocalPositionNed>();
  f.template operator()<Odometry>();
  f.template operator()<HighresImu>();
  f.template operator()<Timesync>();
  f.template operator()<ExtendedSysState>();
  f.template operator()<Statustext>();
  f.template operator()<MessageInterval>();
}

/// The messages above, by id (the parser's default dialect): sorted by id.
const std::array<MessageInfo, 16>& common_messages();
/// The entry of `id` in `table` (sorted by id), or nullptr.
const MessageInfo* find_message(const MessageInfo* table, std::size_t count, std::uint32_t id);

}  // namespace osprey::mavlink
