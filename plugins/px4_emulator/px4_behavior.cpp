#include "px4_behavior.hpp"

#include "osprey/geometry/lie.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace osprey::px4_emulator {

namespace mav = osprey::mavlink;
namespace px4 = osprey::mavlink::px4;
using Eigen::Vector3d;
using px4::AutoSubMode;
using px4::MainMode;
using px4::Result;

namespace {

constexpr std::int64_t kSecond = 1'000'000'000;
/// "Stream any supported setpoint faster than 2 Hz": a longer gap restarts the stream.
constexpr std::int64_t kSignalGap = kSecond / 2;
/// "PX4 enables offboard control only after receiving the signal for more than a second."
constexpr std::int64_t kProofOfLife = kSecond;
/// AUTO.LAND: not descending for this long is on the ground.
constexpr std::int64_t kLandDetect = kSecond;
constexpr std::uint16_t kCmdGetMessageInterval = 510;

constexpr std::uint32_t kModeOffboard = px4::custom_mode(MainMode::Offboard);
constexpr std::uint32_t kModeLoiter = px4::custom_mode(MainMode::Auto, AutoSubMode::Loiter);
constexpr std::uint32_t kModeLand = px4::custom_mode(MainMode::Auto, AutoSubMode::Land);

// MAV_SYS_STATUS_SENSOR bits (common.xml): gyro, accel, mag, absolute pressure, angular rate
// control, attitude stabilization, yaw position, z/altitude control, x/y position control, motor
// outputs; prearm check.
constexpr std::uint32_t kSensors = 1u | 2u | 4u | 8u | 1024u | 2048u | 4096u | 8192u | 16384u | 32768u;
constexpr std::uint32_t kSensorPrearm = 268435456u;

/// A command parameter as a whole number, or -1 when it is not one in [0, 2^24) (a message id, a
/// mode): float-to-integer casts of untrusted values stay defined.
std::int64_t whole(float v) {
  if (!(v >= 0.0f && v < 16777216.0f) || v != std::floor(v)) return -1;
  return static_cast<std::int64_t>(v);
}

std::optional<Stream> stream_param(float message_id);

std::uint32_t time_boot_ms(std::int64_t now) { return static_cast<std::uint32_t>(now / 1'000'000); }
std::uint64_t time_usec(std::int64_t now) { return static_cast<std::uint64_t>(now / 1'000); }

std::array<float, 4> as_float4(const Eigen::Vector4d& q) {
  return {static_cast<float>(q[0]), static_cast<float>(q[1]), static_cast<float>(q[2]), static_cast<float>(q[3])};
}

std::string_view mode_text(MainMode main) {
  switch (main) {
    case MainMode::Manual: return "Manual";
    case MainMode::Altctl: return "Altitude";
    case MainMode::Posctl: return "Position";
    case MainMode::Acro: return "Acro";
    case MainMode::Stabilized: return "Stabilized";
    case MainMode::Rattitude: return "Rattitude";
    default: return "this mode";
  }
}

}  // namespace

std::uint32_t stream_message_id(Stream s) {
  switch (s) {
    case Stream::Heartbeat: return mav::Heartbeat::kInfo.id;
    case Stream::SysStatus: return mav::SysStatus::kInfo.id;
    case Stream::BatteryStatus: return mav::BatteryStatus::kInfo.id;
    case Stream::ExtendedSysState: return mav::ExtendedSysState::kInfo.id;
    case Stream::AttitudeQuaternion: return mav::AttitudeQuaternion::kInfo.id;
    case Stream::LocalPositionNed: return mav::LocalPositionNed::kInfo.id;
    case Stream::Odometry: return mav::Odometry::kInfo.id;
    case Stream::HighresImu: return mav::HighresImu::kInfo.id;
    case Stream::AttitudeTarget: return mav::AttitudeTarget::kInfo.id;
    case Stream::Count: break;
  }
  return std::numeric_limits<std::uint32_t>::max();
}

namespace {
/// The stream of a command's message-id parameter, if it is one.
std::optional<Stream> stream_param(float message_id) {
  const std::int64_t id = whole(message_id);
  for (std::size_t i = 0; i < kStreamCount && id >= 0; ++i)
    if (stream_message_id(static_cast<Stream>(i)) == static_cast<std::uint32_t>(id)) return static_cast<Stream>(i);
  return std::nullopt;
}
}  // namespace

std::optional<Stream> Px4Behavior::stream_of(std::uint32_t message_id) {
  for (std::size_t i = 0; i < kStreamCount; ++i)
    if (stream_message_id(static_cast<Stream>(i)) == message_id) return static_cast<Stream>(i);
  return std::nullopt;
}

Px4Behavior::Px4Behavior(const Px4Config& config, const PositionControl& position, FrameSink& sink)
    : config_(config),
      position_(position),
      sink_(sink),
      encoder_(config.system_id, config.component_id),
      custom_mode_(kModeLoiter),
      intervals_(config.intervals_us) {
  next_due_.fill(0);
}

bool Px4Behavior::offboard_signal_ok(std::int64_t now) const {
  return last_setpoint_ >= 0 && now - last_setpoint_ <= kSignalGap && now - stream_start_ > kProofOfLife;
}

// ---- received frames ------------------------------------------------------------------------------

void Px4Behavior::handle(const mav::Frame& frame, std::int64_t now) {
  ++counters_.frames;
  now_ = now;
  const std::uint8_t sys = frame.system_id, comp = frame.component_id;
  const auto ours = [&](std::uint8_t target_system, std::uint8_t target_component) {
    return (target_system == 0 || target_system == config_.system_id) &&
           (target_component == 0 || target_component == config_.component_id);
  };
  if (auto c = mav::decode<mav::CommandLong>(frame)) {
    if (ours(c->target_system, c->target_component)) on_command(*c, sys, comp, now);
  } else if (auto m = mav::decode<mav::SetMode>(frame)) {
    if (m->target_system != config_.system_id) return;
    // PX4 turns SET_MODE into DO_SET_MODE (base mode, main mode, sub mode) and acknowledges that.
    ++counters_.commands;
    const Result r = set_mode(static_cast<float>(m->base_mode), static_cast<float>((m->custom_mode >> 16) & 0xFF),
                              static_cast<float>((m->custom_mode >> 24) & 0xFF), now);
    send(mav::CommandAck{px4::kCmdDoSetMode, static_cast<std::uint8_t>(r), 0, 0, sys, comp});
  } else if (auto s = mav::decode<mav::SetAttitudeTarget>(frame)) {
    if (ours(s->target_system, s->target_component))
      on_setpoint(*s, now);
    else
      ++counters_.setpoints_ignored;
  } else if (auto t = mav::decode<mav::Timesync>(frame)) {
    if (t->tc1 != 0) return;  // a reply to a request of ours (the emulator sends none)
    if (t->target_system != 0 && t->target_system != config_.system_id) return;
    ++counters_.timesync;
    send(mav::Timesync{now, t->ts1, sys, comp});
  } else if (auto o = mav::decode<mav::Odometry>(frame)) {
    const bool frames_ok = (o->frame_id == px4::kFrameLocalNed || o->frame_id == px4::kFrameLocalFrd) &&
                           o->child_frame_id == px4::kFrameBodyFrd;
    if (!frames_ok || !std::isfinite(o->x) || !std::isfinite(o->y) || !std::isfinite(o->z)) {
      ++counters_.odometry_refused;
      return;
    }
    ++counters_.odometry;
    mocap_position_ = Vector3d(o->x, o->y, o->z);
  }
}

void Px4Behavior::on_setpoint(const mav::SetAttitudeTarget& m, std::int64_t now) {
  const std::uint8_t mask = m.type_mask;
  AttitudeThrustSetpoint sp = offboard_sp_;
  bool rates = false;
  Vector3d body_rates = Vector3d::Zero();
  if (!(mask & px4::kIgnoreAttitude)) {
    const Eigen::Vector4d q(m.q[0], m.q[1], m.q[2], m.q[3]);
    // "A message with attitude enabled and a zero or non-finite q is ignored as a whole."
    if (!q.allFinite() || q.norm() < 1e-3) {
      ++counters_.setpoints_ignored;
      return;
    }
    sp.q = q.normalized();
    sp.yaw_rate = (mask & px4::kIgnoreBodyYawRate) ? 0.0 : static_cast<double>(m.body_yaw_rate);
  } else {
    // The rates branch needs roll and pitch rates.
    if ((mask & px4::kIgnoreBodyRollRate) || (mask & px4::kIgnoreBodyPitchRate)) {
      ++counters_.setpoints_ignored;
      return;
    }
    rates = true;
    body_rates =
        Vector3d(m.body_roll_rate, m.body_pitch_rate, (mask & px4::kIgnoreBodyYawRate) ? 0.0f : m.body_yaw_rate);
    if (!body_rates.allFinite()) {
      ++counters_.setpoints_ignored;
      return;
    }
  }
  if (mask & px4::kThrustBodySet) {
    if (!std::isfinite(m.thrust_body[2])) {
      ++counters_.setpoints_ignored;
      return;
    }
    sp.thrust = std::clamp(-static_cast<double>(m.thrust_body[2]), 0.0, 1.0);
  } else if (!(mask & px4::kIgnoreThrottle)) {
    if (!std::isfinite(m.thrust)) {
      ++counters_.setpoints_ignored;
      return;
    }
    sp.thrust = std::clamp(static_cast<double>(m.thrust), 0.0, 1.0);
  }
  ++counters_.setpoints;
  offboard_sp_ = sp;
  offboard_rates_ = rates;
  offboard_rates_frd_ = body_rates;
  offboard_type_mask_ = mask;
  if (last_setpoint_ < 0 || now - last_setpoint_ > kSignalGap) stream_start_ = now;
  last_setpoint_ = now;
}

void Px4Behavior::on_command(const mav::CommandLong& c, std::uint8_t sys, std::uint8_t comp, std::int64_t now) {
  ++counters_.commands;
  Result r = Result::Unsupported;
  std::optional<Stream> requested;
  std::optional<mav::MessageInterval> interval_reply;
  switch (c.command) {
    case px4::kCmdComponentArmDisarm:
      if (c.param1 == 1.0f || c.param1 == 0.0f)
        r = arm(c.param1 == 1.0f, c.param2 == px4::kForceArmMagic, now);
      else
        r = Result::Denied;
      break;
    case px4::kCmdDoSetMode: r = set_mode(c.param1, c.param2, c.param3, now); break;
    case px4::kCmdNavLand:
      if (armed_ && landed_state_ != px4::LandedState::OnGround) {
        enter(kModeLand);
        failsafe_ = false;
        r = Result::Accepted;
      } else {
        r = Result::TemporarilyRejected;
      }
      break;
    case px4::kCmdSetMessageInterval: r = set_interval(c.param1, c.param2); break;
    case kCmdGetMessageInterval:
      if (const auto s = stream_param(c.param1)) {
        interval_reply = mav::MessageInterval{static_cast<std::int32_t>(interval_us(*s)),
                                              static_cast<std::uint16_t>(stream_message_id(*s))};
        r = Result::Accepted;
      } else {
        r = Result::Denied;
      }
      break;
    case px4::kCmdRequestMessage:
      if (const auto s = stream_param(c.param1)) {
        requested = s;
        r = Result::Accepted;
      } else {
        r = Result::Denied;
      }
      break;
    default: r = Result::Unsupported; break;
  }
  send(mav::CommandAck{c.command, static_cast<std::uint8_t>(r), 0, 0, sys, comp});
  if (interval_reply) send(*interval_reply);
  if (requested) emit(*requested, now);
}

Result Px4Behavior::arm(bool arm, bool force, std::int64_t now) {
  if (arm) {
    if (armed_) return Result::Accepted;
    if (!force && !config_.refuse_arm.empty()) {
      statustext(px4::Severity::Critical, "Arming denied: ", config_.refuse_arm);
      return Result::Denied;
    }
    if (!force && custom_mode_ == kModeOffboard && !offboard_signal_ok(now)) {
      statustext(px4::Severity::Critical, "Arming denied: no offboard signal");
      return Result::Denied;
    }
    armed_ = true;
    armed_at_ = now;
    armed_altitude_ = estimate_.position_ned.z();
    landed_state_ = px4::LandedState::OnGround;
    enter(custom_mode_);  // hold / land: latch the position now
    statustext(px4::Severity::Info, "Armed by external command");
    return Result::Accepted;
  }
  if (!armed_) return Result::Accepted;
  if (!force && landed_state_ != px4::LandedState::OnGround) {
    statustext(px4::Severity::Critical, "Disarming denied: not landed");
    return Result::Denied;
  }
  disarm("Disarmed by external command");
  return Result::Accepted;
}

Result Px4Behavior::set_mode(float base_mode, float main_f, float sub_f, std::int64_t now) {
  const std::int64_t base = whole(base_mode), main_i = whole(main_f), sub_i = whole(sub_f);
  if (base < 0 || !(base & px4::kModeFlagCustomModeEnabled)) return Result::Unsupported;
  if (main_i < 0 || main_i > 255 || sub_i < 0 || sub_i > 255) return Result::Unsupported;
  const auto main = static_cast<MainMode>(main_i);
  const auto sub = static_cast<AutoSubMode>(sub_i);
  switch (main) {
    case MainMode::Offboard:
      if (!config_.refuse_offboard.empty()) {
        statustext(px4::Severity::Critical, "Switching to Offboard denied: ", config_.refuse_offboard);
        return Result::Denied;
      }
      if (custom_mode_ == kModeOffboard && !failsafe_) return Result::Accepted;
      if (!offboard_signal_ok(now)) {
        statustext(px4::Severity::Critical, "Switching to Offboard is currently not possible");
        return Result::TemporarilyRejected;
      }
      enter(kModeOffboard);
      failsafe_ = false;
      return Result::Accepted;
    case MainMode::Auto:
      if (sub == AutoSubMode::Loiter || sub == AutoSubMode::Land) {
        enter(sub == AutoSubMode::Loiter ? kModeLoiter : kModeLand);
        failsafe_ = false;
        return Result::Accepted;
      }
      statustext(px4::Severity::Critical, "Switching to this AUTO mode is not supported by the emulator");
      return Result::Unsupported;
    case MainMode::Manual:
    case MainMode::Altctl:
    case MainMode::Posctl:
    case MainMode::Acro:
    case MainMode::Stabilized:
    case MainMode::Rattitude:
      statustext(px4::Severity::Critical, mode_text(main), ": not possible without RC");
      return Result::Denied;
  }
  return Result::Unsupported;
}

Result Px4Behavior::set_interval(float message_id, float interval) {
  const auto s = stream_param(message_id);
  if (!s || !std::isfinite(interval) || interval > 3.6e9f) return Result::Denied;  // at most an hour
  const std::size_t i = static_cast<std::size_t>(*s);
  if (interval == -1.0f) {
    intervals_[i] = -1;
  } else if (interval == 0.0f) {
    intervals_[i] = config_.intervals_us[i];
  } else if (interval > 0.0f) {
    intervals_[i] = std::max<std::int64_t>(1, static_cast<std::int64_t>(interval));
  } else {
    return Result::Denied;
  }
  next_due_[i] = now_;
  return Result::Accepted;
}

void Px4Behavior::enter(std::uint32_t mode) {
  custom_mode_ = mode;
  if (mode == kModeLoiter || mode == kModeLand) {
    hold_position_ = estimate_.position_ned;
    hold_yaw_ = geometry::yaw_from_wxyz(estimate_.q);
    position_.reset();
    still_since_ = -1;
  }
}

void Px4Behavior::disarm(const char* why) {
  armed_ = false;
  landed_state_ = px4::LandedState::OnGround;
  statustext(px4::Severity::Info, why);
}

void Px4Behavior::statustext(px4::Severity severity, std::string_view text, std::string_view more) {
  mav::Statustext m;
  m.severity = static_cast<std::uint8_t>(severity);
  m.set_text(text);
  for (std::size_t i = 0; i < more.size() && text.size() + i < m.text.size(); ++i) m.text[text.size() + i] = more[i];
  m.id = 0;  // one chunk
  send(m);
  sink_.statustext_sent(severity, m.text_view());
}

// ---- the control step -----------------------------------------------------------------------------

void Px4Behavior::update(std::int64_t now, const VehicleEstimate& estimate, double dt) {
  estimate_ = estimate;
  now_ = now;

  if (armed_) {
    const double climbed = armed_altitude_ - estimate.position_ned.z();
    if (landed_state_ == px4::LandedState::OnGround && climbed > config_.takeoff_height)
      landed_state_ = px4::LandedState::InAir;
    const bool airborne = landed_state_ != px4::LandedState::OnGround;
    if (airborne) landed_state_ = custom_mode_ == kModeLand ? px4::LandedState::Landing : px4::LandedState::InAir;

    if (custom_mode_ == kModeLand && airborne) {
      const bool still = std::abs(estimate.velocity_ned.z()) < 0.1 && estimate.velocity_ned.head<2>().norm() < 0.3;
      if (!still) {
        still_since_ = -1;
      } else if (still_since_ < 0) {
        still_since_ = now;
      } else if (now - still_since_ > kLandDetect) {
        statustext(px4::Severity::Info, "Landing detected");
        disarm("Disarmed by landing");
      }
    }
    if (armed_ && landed_state_ == px4::LandedState::OnGround && config_.disarm_preflight_s > 0 &&
        now - armed_at_ > static_cast<std::int64_t>(config_.disarm_preflight_s * 1e9))
      disarm("Disarmed: no takeoff");

    // Offboard loss: COM_OF_LOSS_T without a setpoint leaves offboard for COM_OBL_RC_ACT, for good.
    if (armed_ && custom_mode_ == kModeOffboard &&
        now - last_setpoint_ > static_cast<std::int64_t>(config_.offboard_loss_timeout_s * 1e9)) {
      failsafe_ = true;
      ++counters_.failsafes;
      const bool land = config_.loss_action == OffboardLossAction::Land;
      enter(land ? kModeLand : kModeLoiter);
      statustext(px4::Severity::Critical,
                 land ? "Failsafe: offboard signal lost, landing" : "Failsafe: offboard signal lost, holding");
    }
  }
  if (!armed_) landed_state_ = px4::LandedState::OnGround;

  // Battery: the current follows the thrust (thrust^1.5, as a rotor's power), the voltage the charge.
  const BatteryConfig& b = config_.battery;
  const double hover = std::max(1e-3, position_.hover_thrust());
  battery_current_ = b.idle_current_a + (armed_ ? b.hover_current_a * std::pow(applied_thrust_ / hover, 1.5) : 0.0);
  consumed_mah_ += battery_current_ * dt / 3.6;
  battery_remaining_ = std::clamp(1.0 - consumed_mah_ / b.capacity_mah, 0.0, 1.0);

  for (std::size_t i = 0; i < kStreamCount; ++i) {
    if (intervals_[i] <= 0 || now < next_due_[i]) continue;
    emit(static_cast<Stream>(i), now);
    next_due_[i] += intervals_[i] * 1000;
    if (next_due_[i] <= now) next_due_[i] = now + intervals_[i] * 1000;
  }
}

std::optional<AttitudeThrustSetpoint> Px4Behavior::setpoint(const VehicleEstimate& estimate, double dt) {
  if (!armed_) {
    applied_thrust_ = 0.0;
    return std::nullopt;
  }
  AttitudeThrustSetpoint sp;
  const double yaw = geometry::yaw_from_wxyz(estimate.q);
  const Eigen::Quaterniond level(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()));
  sp.q = Eigen::Vector4d(level.w(), level.x(), level.y(), level.z());  // idle on the ground
  std::uint8_t mask = px4::kIgnoreBodyRollRate | px4::kIgnoreBodyPitchRate | px4::kIgnoreBodyYawRate;
  const bool on_ground = landed_state_ == px4::LandedState::OnGround;
  if (custom_mode_ == kModeOffboard) {
    sp = offboard_sp_;
    mask = offboard_type_mask_;
    if (offboard_rates_) {
      // Body rates: an attitude ahead of the estimate by rate / P, so that the attitude loop asks
      // about the commanded rate (the control core has no rate-setpoint entry).
      const Vector3d rotation(offboard_rates_frd_.x() / config_.attitude_p.x(),
                              offboard_rates_frd_.y() / config_.attitude_p.y(), 0.0);
      const Eigen::Quaterniond q_now(estimate.q[0], estimate.q[1], estimate.q[2], estimate.q[3]);
      Eigen::Quaterniond q_d = q_now.normalized();
      if (rotation.norm() > 0)
        q_d = q_d * Eigen::Quaterniond(Eigen::AngleAxisd(rotation.norm(), rotation.normalized()));
      sp.q = Eigen::Vector4d(q_d.w(), q_d.x(), q_d.y(), q_d.z());
      sp.yaw_rate = offboard_rates_frd_.z();
    }
  } else if (!on_ground && (custom_mode_ == kModeLoiter || custom_mode_ == kModeLand)) {
    const PositionEstimate e{estimate.position_ned, estimate.velocity_ned, estimate.q};
    sp = position_.step(e, hold_position_, hold_yaw_, custom_mode_ == kModeLand ? config_.land_speed : 0.0, dt);
  } else {
    sp.thrust = 0.0;
  }
  applied_ = sp;
  applied_mask_ = mask;
  applied_thrust_ = sp.thrust;
  return sp;
}

// ---- telemetry ------------------------------------------------------------------------------------

void Px4Behavior::emit(Stream s, std::int64_t now) {
  ++counters_.sent[static_cast<std::size_t>(s)];
  const VehicleEstimate& e = estimate_;
  const BatteryConfig& b = config_.battery;
  const double cell_v = b.cell_empty_v + (b.cell_full_v - b.cell_empty_v) * battery_remaining_;
  const auto cells = static_cast<std::size_t>(std::clamp(b.cells, 1, 10));
  const auto millivolts = static_cast<std::uint16_t>(std::lround(cell_v * 1000.0 * static_cast<double>(cells)));
  const auto centiamps = static_cast<std::int16_t>(std::lround(battery_current_ * 100.0));
  const auto percent = static_cast<std::int8_t>(std::lround(battery_remaining_ * 100.0));
  switch (s) {
    case Stream::Heartbeat: {
      mav::Heartbeat m;
      m.custom_mode = custom_mode_;
      m.type = px4::kTypeQuadrotor;
      m.autopilot = px4::kAutopilotPx4;
      m.base_mode = px4::kModeFlagCustomModeEnabled | px4::kModeFlagAuto | px4::kModeFlagGuided |
                    px4::kModeFlagStabilize | (armed_ ? px4::kModeFlagSafetyArmed : 0);
      const px4::SystemState state =
          failsafe_ ? px4::SystemState::Critical : (armed_ ? px4::SystemState::Active : px4::SystemState::Standby);
      m.system_status = static_cast<std::uint8_t>(state);
      m.mavlink_version = 3;
      send(m);
      break;
    }
    case Stream::SysStatus: {
      mav::SysStatus m;
      m.onboard_control_sensors_present = kSensors | kSensorPrearm;
      m.onboard_control_sensors_enabled = kSensors | kSensorPrearm;
      m.onboard_control_sensors_health = kSensors | (config_.refuse_arm.empty() ? kSensorPrearm : 0u);
      m.load = 200;
      m.voltage_battery = millivolts;
      m.current_battery = centiamps;
      m.battery_remaining = percent;
      send(m);
      break;
    }
    case Stream::BatteryStatus: {
      mav::BatteryStatus m;
      m.current_consumed = static_cast<std::int32_t>(std::lround(consumed_mah_));
      m.energy_consumed = -1;
      m.temperature = std::numeric_limits<std::int16_t>::max();
      m.voltages.fill(std::numeric_limits<std::uint16_t>::max());
      for (std::size_t i = 0; i < cells; ++i) m.voltages[i] = static_cast<std::uint16_t>(std::lround(cell_v * 1000.0));
      m.voltages_ext.fill(0);
      m.current_battery = centiamps;
      m.id = 0;
      m.battery_function = 1;  // MAV_BATTERY_FUNCTION_ALL
      m.type = 1;              // MAV_BATTERY_TYPE_LIPO
      m.battery_remaining = percent;
      m.time_remaining = static_cast<std::int32_t>(
          std::lround((b.capacity_mah - consumed_mah_) * 3.6 / std::max(battery_current_, 1e-3)));
      m.charge_state = 1;  // MAV_BATTERY_CHARGE_STATE_OK
      send(m);
      break;
    }
    case Stream::ExtendedSysState: {
      mav::ExtendedSysState m;
      m.vtol_state = 0;  // MAV_VTOL_STATE_UNDEFINED: not a VTOL
      m.landed_state = static_cast<std::uint8_t>(landed_state_);
      send(m);
      break;
    }
    case Stream::AttitudeQuaternion: {
      mav::AttitudeQuaternion m;
      m.time_boot_ms = time_boot_ms(now);
      const auto q = as_float4(e.q);
      m.q1 = q[0], m.q2 = q[1], m.q3 = q[2], m.q4 = q[3];
      m.rollspeed = static_cast<float>(e.rates_frd.x());
      m.pitchspeed = static_cast<float>(e.rates_frd.y());
      m.yawspeed = static_cast<float>(e.rates_frd.z());
      send(m);
      break;
    }
    case Stream::LocalPositionNed: {
      mav::LocalPositionNed m;
      m.time_boot_ms = time_boot_ms(now);
      m.x = static_cast<float>(e.position_ned.x());
      m.y = static_cast<float>(e.position_ned.y());
      m.z = static_cast<float>(e.position_ned.z());
      m.vx = static_cast<float>(e.velocity_ned.x());
      m.vy = static_cast<float>(e.velocity_ned.y());
      m.vz = static_cast<float>(e.velocity_ned.z());
      send(m);
      break;
    }
    case Stream::Odometry: {
      mav::Odometry m;
      m.time_usec = time_usec(now);
      m.x = static_cast<float>(e.position_ned.x());
      m.y = static_cast<float>(e.position_ned.y());
      m.z = static_cast<float>(e.position_ned.z());
      m.q = as_float4(e.q);
      m.vx = static_cast<float>(e.velocity_frd.x());
      m.vy = static_cast<float>(e.velocity_frd.y());
      m.vz = static_cast<float>(e.velocity_frd.z());
      m.rollspeed = static_cast<float>(e.rates_frd.x());
      m.pitchspeed = static_cast<float>(e.rates_frd.y());
      m.yawspeed = static_cast<float>(e.rates_frd.z());
      m.pose_covariance.fill(0.0f);
      m.velocity_covariance.fill(0.0f);
      m.pose_covariance[0] = std::numeric_limits<float>::quiet_NaN();  // unknown
      m.velocity_covariance[0] = std::numeric_limits<float>::quiet_NaN();
      m.frame_id = px4::kFrameLocalNed;
      m.child_frame_id = px4::kFrameBodyFrd;
      send(m);
      break;
    }
    case Stream::HighresImu: {
      mav::HighresImu m;
      m.time_usec = time_usec(e.imu_time_ns >= 0 ? std::min(e.imu_time_ns, now) : now);
      m.xacc = static_cast<float>(e.accel_frd.x());
      m.yacc = static_cast<float>(e.accel_frd.y());
      m.zacc = static_cast<float>(e.accel_frd.z());
      m.xgyro = static_cast<float>(e.gyro_frd.x());
      m.ygyro = static_cast<float>(e.gyro_frd.y());
      m.zgyro = static_cast<float>(e.gyro_frd.z());
      m.fields_updated = 0x3F;  // accelerometer and gyroscope
      send(m);
      break;
    }
    case Stream::AttitudeTarget: {
      mav::AttitudeTarget m;
      m.time_boot_ms = time_boot_ms(now);
      m.q = as_float4(applied_.q);
      m.body_roll_rate = static_cast<float>(offboard_rates_ ? offboard_rates_frd_.x() : 0.0);
      m.body_pitch_rate = static_cast<float>(offboard_rates_ ? offboard_rates_frd_.y() : 0.0);
      m.body_yaw_rate = static_cast<float>(offboard_rates_ ? offboard_rates_frd_.z() : applied_.yaw_rate);
      m.thrust = static_cast<float>(applied_.thrust);
      m.type_mask = applied_mask_;
      send(m);
      break;
    }
    case Stream::Count: break;
  }
}

}  // namespace osprey::px4_emulator
