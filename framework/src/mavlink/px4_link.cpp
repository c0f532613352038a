#include "osprey/mavlink/px4_link.hpp"

#include <linux/sockios.h>
#include <sys/ioctl.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <limits>

#include "osprey/geometry/px4_frames.hpp"

namespace osprey::mavlink::px4 {
namespace {

namespace frames = osprey::geometry::px4;
using msg::VehicleStatus;

constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();

template <class D>
bool finite(const Eigen::MatrixBase<D>& v) {
  return v.allFinite();
}

LinkEvent event(LinkEvent::Kind kind, const CommandOutcome* command = nullptr, int engage_state = 0,
                std::string_view text = {}, int severity = 0) {
  LinkEvent e;
  e.kind = kind;
  e.command = command;
  e.engage_state = engage_state;
  e.text = text;
  e.severity = severity;
  return e;
}

/// How long the datagram just read from `fd` waited in the socket before it was read [ns]: the
/// kernel's receive stamp (SIOCGSTAMPNS, CLOCK_REALTIME; the first call turns stamping on and may
/// fail) against the clock now. Nothing (-1) for a descriptor without stamps (serial, in-memory).
std::int64_t datagram_wait_ns(int fd) {
  if (fd < 0) return -1;
  timespec stamp{}, now{};
  if (::ioctl(fd, SIOCGSTAMPNS, &stamp) != 0 || ::clock_gettime(CLOCK_REALTIME, &now) != 0) return -1;
  const std::int64_t wait = (static_cast<std::int64_t>(now.tv_sec) - stamp.tv_sec) * kNanosecondsPerSecond +
                            (static_cast<std::int64_t>(now.tv_nsec) - stamp.tv_nsec);
  return wait >= 0 && wait < kNanosecondsPerSecond ? wait : -1;  // a clock step: not usable
}

}  // namespace

std::vector<MessageRate> default_message_rates() {
  return {
      {HighresImu::kInfo.id, 100.0}, {AttitudeQuaternion::kInfo.id, 100.0}, {LocalPositionNed::kInfo.id, 50.0},
      {SysStatus::kInfo.id, 2.0},    {BatteryStatus::kInfo.id, 1.0},        {ExtendedSysState::kInfo.id, 2.0},
  };
}

Link::Link(transport::ByteTransport& transport, LinkConfig config, LinkEventSink* sink)
    : transport_(transport),
      config_(std::move(config)),
      sink_(sink),
      encoder_(config_.system_id, config_.component_id),
      parser_(ParserConfig{.signing_key = config_.signing_key}),
      target_system_(config_.target_system) {
  if (config_.signing_key) encoder_.enable_signing(*config_.signing_key, 0);
}

// ---- receiving ---------------------------------------------------------------------------------

void Link::poll(Time now) {
  for (std::size_t i = 0; i < config_.max_reads_per_poll; ++i) {
    const std::size_t n = transport_.read(std::span<std::uint8_t>(in_));
    if (n == 0) break;
    std::span<const std::uint8_t> rest(in_.data(), n);
    while (const Frame* frame = parser_.next(rest)) handle(*frame, now);
    if (transport_.message_boundaries())
      while (const Frame* frame = parser_.finish()) handle(*frame, now);
  }
}

void Link::handle(const Frame& frame, Time now) {
  if (frame.message_id == Heartbeat::kInfo.id && target_system_ == 0) {
    // Adopt the first autopilot heard: a HEARTBEAT of the target component that is not a GCS or
    // another companion.
    const Heartbeat hb = *decode<Heartbeat>(frame);
    if (frame.component_id == config_.target_component && hb.autopilot != kAutopilotInvalid && hb.type != kTypeGcs &&
        hb.type != kTypeOnboardController)
      target_system_ = frame.system_id;
  }
  if (target_system_ == 0 || frame.system_id != target_system_) {
    ++stats_.frames_ignored;
    return;
  }
  ++stats_.frames_received;
  const auto& table = common_messages();
  if (frame.info >= table.data() && frame.info < table.data() + table.size())
    ++received_[static_cast<std::size_t>(frame.info - table.data())];

  switch (frame.message_id) {
    case Heartbeat::kInfo.id:
      if (frame.component_id == config_.target_component) on_heartbeat(frame, *decode<Heartbeat>(frame), now);
      break;
    case CommandAck::kInfo.id: {
      const CommandAck ack = *decode<CommandAck>(frame);
      // An ACK addressed elsewhere (extension fields set) is another component's.
      if ((ack.target_system == 0 || ack.target_system == config_.system_id) &&
          (ack.target_component == 0 || ack.target_component == config_.component_id))
        on_ack(ack, now);
      break;
    }
    case Timesync::kInfo.id: on_timesync(frame, *decode<Timesync>(frame), now); break;
    case Statustext::kInfo.id: on_statustext(*decode<Statustext>(frame), now); break;
    case HighresImu::kInfo.id: {
      const HighresImu m = *decode<HighresImu>(frame);
      imu_.stamp = to_osprey_time(static_cast<std::int64_t>(m.time_usec) * 1000, now);
      imu_.angular_velocity = frames::flu_from_frd(geometry::Vector3(m.xgyro, m.ygyro, m.zgyro));
      imu_.linear_acceleration = frames::flu_from_frd(geometry::Vector3(m.xacc, m.yacc, m.zacc));
      imu_fresh_ = true;
      break;
    }
    case AttitudeQuaternion::kInfo.id: {
      const AttitudeQuaternion m = *decode<AttitudeQuaternion>(frame);
      pose_.stamp = to_osprey_time(static_cast<std::int64_t>(m.time_boot_ms) * 1'000'000, now);
      Eigen::Vector4d q = frames::enu_flu_quaternion_from_ned_frd(Eigen::Vector4d(m.q1, m.q2, m.q3, m.q4));
      const double norm = q.norm();
      if (!(norm > 1e-3) || !q.allFinite()) break;
      q /= norm;
      if (q(0) < 0) q = -q;
      pose_.orientation = q;
      pose_fresh_ = true;
      break;
    }
    case LocalPositionNed::kInfo.id: {
      const LocalPositionNed m = *decode<LocalPositionNed>(frame);
      pose_.position = frames::enu_from_ned(geometry::Vector3(m.x, m.y, m.z));
      break;
    }
    case SysStatus::kInfo.id: {
      const SysStatus m = *decode<SysStatus>(frame);
      const double nan = std::numeric_limits<double>::quiet_NaN();
      battery_.stamp = now;
      battery_.voltage_v = m.voltage_battery == 0xFFFF ? nan : m.voltage_battery * 1e-3;
      battery_.current_a = m.current_battery < 0 ? nan : m.current_battery * 1e-2;
      battery_.remaining = m.battery_remaining < 0 ? nan : m.battery_remaining * 1e-2;
      battery_fresh_ = true;
      break;
    }
    case BatteryStatus::kInfo.id: {
      const BatteryStatus m = *decode<BatteryStatus>(frame);
      battery_.stamp = now;
      if (m.current_consumed >= 0) battery_.consumed_mah = m.current_consumed;
      battery_fresh_ = true;
      break;
    }
    case ExtendedSysState::kInfo.id: landed_state_ = decode<ExtendedSysState>(frame)->landed_state; break;
    default: break;
  }
}

void Link::on_heartbeat(const Frame& frame, const Heartbeat& hb, Time now) {
  heartbeat_ = hb;
  identity_ = {frame.system_id, frame.component_id, hb.type, hb.autopilot, hb.mavlink_version};
  last_heartbeat_ = now;
  if (!connected_) {
    connected_ = true;
    emit(event(LinkEvent::Kind::Connected));
    request_message_rates();
    next_timesync_ = now;  // measure the clock at once
  }
}

void Link::on_ack(const CommandAck& ack, Time now) {
  if (!in_flight_ || ack.command != current_.command.command) return;
  if (ack.result == static_cast<std::uint8_t>(Result::InProgress)) {
    current_.deadline = now + config_.command_timeout;  // still working: wait again, no resend
    return;
  }
  complete(ack.result, now);
}

void Link::on_timesync(const Frame& frame, const Timesync& ts, Time now) {
  if (ts.tc1 == 0) {
    // The autopilot's request: our time in tc1, its ts1 back.
    Timesync reply;
    reply.tc1 = now;
    reply.ts1 = ts.ts1;
    reply.target_system = frame.system_id;
    reply.target_component = frame.component_id;
    send(reply);
    return;
  }
  // A reply: ours only when it echoes one of our recent requests.
  if ((ts.target_system != 0 && ts.target_system != config_.system_id) ||
      (ts.target_component != 0 && ts.target_component != config_.component_id))
    return;
  if (std::find(sent_ts1_.begin(), sent_ts1_.end(), ts.ts1) == sent_ts1_.end() || ts.ts1 > now) return;
  // The reply's arrival, not the step that read it: the owner polls once a step, so a reply waits
  // up to a period in the socket, which the midpoint below would take for half a round trip's
  // asymmetry (at 250 Hz, an offset up to 2 ms off). A UDP datagram's kernel receive stamp says
  // how long it waited; elsewhere (serial) the read time stands.
  Time received = now;
  if (transport_.message_boundaries())
    if (const std::int64_t wait = datagram_wait_ns(transport_.native_handle()); wait >= 0)
      received = std::max<Time>(ts.ts1, now - wait);
  const std::int64_t rtt = received - ts.ts1;
  if (rtt > config_.timesync_max_rtt) {
    ++stats_.timesync_discarded;
    return;
  }
  const std::int64_t offset = ts.tc1 - (ts.ts1 + rtt / 2);
  // A jump far beyond the round trips (an autopilot reboot, a restarted simulation) restarts the filter.
  if (clock_synced_ && std::llabs(offset - clock_offset_ns_) > kNanosecondsPerSecond / 2) sample_count_ = 0;
  samples_[sample_next_] = {rtt, offset};
  sample_next_ = (sample_next_ + 1) % kTimesyncWindow;
  sample_count_ = std::min(sample_count_ + 1, kTimesyncWindow);
  ++stats_.timesync_samples;
  // Min-RTT filter: the sample with the shortest round trip of the window (the newest of equals).
  std::size_t best = (sample_next_ + kTimesyncWindow - 1) % kTimesyncWindow;
  for (std::size_t k = 1; k < sample_count_; ++k) {
    const std::size_t i = (sample_next_ + kTimesyncWindow - 1 - k) % kTimesyncWindow;
    if (samples_[i].rtt < samples_[best].rtt) best = i;
  }
  clock_offset_ns_ = samples_[best].offset;
  clock_offset_rtt_ns_ = samples_[best].rtt;
  clock_synced_ = true;
}

void Link::on_statustext(const Statustext& st, Time now) {
  last_text_ = st;
  last_text_time_ = now;
  const std::string_view text = last_text_.text_view();
  emit(event(LinkEvent::Kind::StatusText, nullptr, 0, text, st.severity));
  if (outcome_waiting_text_) {
    std::copy_n(text.data(), text.size(), last_command_.text.data());
    last_command_.text[text.size()] = '\0';
    report_outcome();
  }
}

// ---- commands ----------------------------------------------------------------------------------

bool Link::queue_command(const CommandLong& command) {
  if (queue_size_ == kCommandQueue) {
    ++stats_.commands_dropped;
    return false;
  }
  PendingCommand& p = queue_[(queue_head_ + queue_size_) % kCommandQueue];
  p.command = command;
  p.attempts = 0;
  ++queue_size_;
  return true;
}

void Link::send_next_command(Time now) {
  if (in_flight_) {
    if (now < current_.deadline) return;
    if (current_.attempts > config_.command_retries) {
      complete(VehicleStatus::kResultTimeout, now);
      return;
    }
  } else {
    if (queue_size_ == 0) return;
    current_ = queue_[queue_head_];
    queue_head_ = (queue_head_ + 1) % kCommandQueue;
    --queue_size_;
    in_flight_ = true;
    current_first_sent_ = now;
  }
  current_.command.target_system = target_system_;
  current_.command.target_component = config_.target_component;
  current_.command.confirmation = static_cast<std::uint8_t>(std::min(current_.attempts, 255));
  ++current_.attempts;
  current_.deadline = now + config_.command_timeout;
  ++stats_.commands_sent;
  send(current_.command);
}

void Link::complete(int result, Time now) {
  in_flight_ = false;
  last_command_ = {};
  last_command_.command = current_.command.command;
  last_command_.result = result;
  last_command_.attempts = current_.attempts;
  if (result == static_cast<int>(Result::Accepted)) {
    ++stats_.commands_accepted;
    emit(event(LinkEvent::Kind::CommandAccepted, &last_command_));
  } else {
    if (result == VehicleStatus::kResultTimeout)
      ++stats_.commands_timed_out;
    else
      ++stats_.commands_refused;
    // The STATUSTEXT PX4 sends with a refusal ("Arming denied: ...") may come just before the ACK
    // or just after it: take one received since the command was first sent, or wait a little.
    // A timeout is reported at once, with a text received while it was tried, if any.
    if (last_text_time_ >= current_first_sent_) {
      const std::string_view text = last_text_.text_view();
      std::copy_n(text.data(), text.size(), last_command_.text.data());
      report_outcome();
    } else if (result == VehicleStatus::kResultTimeout) {
      report_outcome();
    } else {
      outcome_waiting_text_ = true;
      outcome_report_at_ = now + config_.statustext_grace;
    }
  }
  if (awaiting_ack_ && last_command_.command == engage_command_) {
    awaiting_ack_ = false;
    if (result != static_cast<int>(Result::Accepted)) {
      set_state(VehicleStatus::kFailed);
    } else {
      state_since_ = now;  // the HEARTBEAT must show the effect within heartbeat_timeout from here
    }
  }
}

void Link::report_outcome() {
  outcome_waiting_text_ = false;
  emit(event(last_command_.result == VehicleStatus::kResultTimeout ? LinkEvent::Kind::CommandTimedOut
                                                                   : LinkEvent::Kind::CommandRefused,
             &last_command_));
}

void Link::request_message_rates() {
  for (const MessageRate& r : config_.message_rates) {
    CommandLong c;
    c.command = kCmdSetMessageInterval;
    c.param1 = static_cast<float>(r.message_id);
    c.param2 = r.rate_hz > 0 ? static_cast<float>(1e6 / r.rate_hz) : -1.0f;
    queue_command(c);
  }
}

void Link::request_engage(Time now) {
  const EngageState s = engage_state_;
  if (s == VehicleStatus::kIdle || s == VehicleStatus::kFailed || s == VehicleStatus::kDisengaged) {
    state_since_ = now;
    set_state(VehicleStatus::kStreaming);
  }
}

void Link::arm(Time) {
  CommandLong c;
  c.command = kCmdComponentArmDisarm;
  c.param1 = 1;
  queue_command(c);
}

void Link::disarm(Time, bool force) {
  CommandLong c;
  c.command = kCmdComponentArmDisarm;
  c.param1 = 0;
  c.param2 = force ? kForceArmMagic : 0.0f;
  queue_command(c);
  awaiting_ack_ = false;
  set_state(VehicleStatus::kIdle);
}

void Link::land(Time) {
  CommandLong c;
  c.command = kCmdNavLand;
  c.param4 = kNaNf;  // yaw, latitude, longitude, altitude: NaN = the current ones
  c.param5 = kNaNf;
  c.param6 = kNaNf;
  c.param7 = kNaNf;
  queue_command(c);
  awaiting_ack_ = false;
  set_state(VehicleStatus::kIdle);
}

void Link::hold(Time) {
  CommandLong c;
  c.command = kCmdDoSetMode;
  c.param1 = kModeFlagCustomModeEnabled;
  c.param2 = static_cast<float>(MainMode::Auto);
  c.param3 = static_cast<float>(AutoSubMode::Loiter);
  queue_command(c);
  awaiting_ack_ = false;
  set_state(VehicleStatus::kIdle);
}

// ---- the periodic part -------------------------------------------------------------------------

void Link::update(Time now) {
  if (now >= next_heartbeat_) {
    Heartbeat hb;
    hb.type = config_.heartbeat_type;
    hb.autopilot = kAutopilotInvalid;
    hb.system_status = static_cast<std::uint8_t>(SystemState::Active);
    send(hb);
    next_heartbeat_ = now + config_.heartbeat_period;
  }
  if (connected_ && now - last_heartbeat_ > config_.heartbeat_timeout) lose_link();
  if (connected_ && now >= next_timesync_) {
    Timesync ts;
    ts.tc1 = 0;
    ts.ts1 = now;
    ts.target_system = target_system_;
    ts.target_component = config_.target_component;
    sent_ts1_[sent_ts1_next_] = now;
    sent_ts1_next_ = (sent_ts1_next_ + 1) % sent_ts1_.size();
    send(ts);
    // Faster until the window has a few samples.
    next_timesync_ = now + (sample_count_ < 4 ? config_.timesync_period / 10 : config_.timesync_period);
  }
  if (outcome_waiting_text_ && now >= outcome_report_at_) report_outcome();
  if (connected_) send_next_command(now);
  advance_engagement(now);
}

void Link::lose_link() {
  connected_ = false;
  ++stats_.link_losses;
  emit(event(LinkEvent::Kind::LinkLost));
  // Abandon the commands: the autopilot may have rebooted; what is still wanted is asked again.
  if (in_flight_) {
    in_flight_ = false;
    if (awaiting_ack_) awaiting_ack_ = false;
  }
  queue_size_ = 0;
  const EngageState s = engage_state_;
  if (s == VehicleStatus::kEngaged)
    set_state(VehicleStatus::kDisengaged);
  else if (s == VehicleStatus::kSettingMode || s == VehicleStatus::kArming)
    set_state(VehicleStatus::kFailed);
}

void Link::set_state(EngageState state) {
  if (state == engage_state_) return;
  engage_state_ = state;
  emit(event(LinkEvent::Kind::StateChanged, nullptr, state));
}

void Link::advance_engagement(Time now) {
  const bool streaming = last_setpoint_ >= 0 && now - last_setpoint_ <= config_.setpoint_max_gap;
  if (!streaming) stream_since_ = -1;
  switch (engage_state_) {
    case VehicleStatus::kStreaming: {
      if (!connected_ || !streaming || now - stream_since_ <= config_.setpoint_proof) return;
      if (offboard() && armed()) {
        set_state(VehicleStatus::kEngaged);
      } else if (offboard()) {
        arm(now);
        engage_command_ = kCmdComponentArmDisarm;
        awaiting_ack_ = true;
        state_since_ = now;
        set_state(VehicleStatus::kArming);
      } else {
        CommandLong c;
        c.command = kCmdDoSetMode;
        c.param1 = kModeFlagCustomModeEnabled;
        c.param2 = static_cast<float>(MainMode::Offboard);
        queue_command(c);
        engage_command_ = kCmdDoSetMode;
        awaiting_ack_ = true;
        state_since_ = now;
        set_state(VehicleStatus::kSettingMode);
      }
      return;
    }
    case VehicleStatus::kSettingMode:
    case VehicleStatus::kArming: {
      if (awaiting_ack_) return;  // the command's own timeout and retries bound this wait
      const bool setting_mode = engage_state_ == VehicleStatus::kSettingMode;
      if (setting_mode && offboard()) {
        if (armed()) {
          set_state(VehicleStatus::kEngaged);
        } else {
          arm(now);
          engage_command_ = kCmdComponentArmDisarm;
          awaiting_ack_ = true;
          state_since_ = now;
          set_state(VehicleStatus::kArming);
        }
      } else if (!setting_mode && armed() && offboard()) {
        set_state(VehicleStatus::kEngaged);
      } else if (now - state_since_ > config_.heartbeat_timeout) {
        set_state(VehicleStatus::kFailed);  // accepted, but the HEARTBEAT never showed it
      }
      return;
    }
    case VehicleStatus::kEngaged:
      if (!armed() || !offboard()) set_state(VehicleStatus::kDisengaged);
      return;
    default: return;
  }
}

// ---- sending setpoints -------------------------------------------------------------------------

bool Link::send_setpoint(const msg::VehicleAttitudeSetpoint& sp, Time now) {
  if (!finite(sp.orientation) || !finite(sp.body_rates) || !std::isfinite(sp.thrust) || sp.orientation.norm() < 1e-3) {
    ++stats_.setpoints_invalid;
    return false;
  }
  SetAttitudeTarget m;
  m.time_boot_ms =
      static_cast<std::uint32_t>(((clock_synced_ ? now + clock_offset_ns_ : now) / 1'000'000) & 0xFFFFFFFFll);
  const Eigen::Vector4d q = frames::ned_frd_quaternion_from_enu_flu(sp.orientation.normalized());
  for (int i = 0; i < 4; ++i) m.q[static_cast<std::size_t>(i)] = static_cast<float>(q(i));
  if (config_.send_body_rates) {
    const geometry::Vector3 w = frames::frd_from_flu(sp.body_rates);
    m.body_roll_rate = static_cast<float>(w.x());
    m.body_pitch_rate = static_cast<float>(w.y());
    m.body_yaw_rate = static_cast<float>(w.z());
  } else {
    m.type_mask = kIgnoreBodyRollRate | kIgnoreBodyPitchRate | kIgnoreBodyYawRate;
  }
  m.thrust = static_cast<float>(std::clamp(sp.thrust, 0.0, 1.0));
  m.target_system = target_system_;
  m.target_component = config_.target_component;
  send(m);
  ++stats_.setpoints_sent;
  if (stream_since_ < 0 || last_setpoint_ < 0 || now - last_setpoint_ > config_.setpoint_max_gap) stream_since_ = now;
  last_setpoint_ = now;
  return true;
}

bool Link::send_mocap(const msg::Pose& pose, Time now) {
  if (!finite(pose.position) || !finite(pose.orientation) || pose.orientation.norm() < 1e-3) {
    ++stats_.mocap_invalid;
    return false;
  }
  (void)now;
  Odometry m;
  m.time_usec = static_cast<std::uint64_t>(std::max<Time>(pose.stamp, 0) / 1000);
  const geometry::Vector3 p = frames::ned_from_enu(pose.position);
  m.x = static_cast<float>(p.x());
  m.y = static_cast<float>(p.y());
  m.z = static_cast<float>(p.z());
  const Eigen::Vector4d q = frames::ned_frd_quaternion_from_enu_flu(pose.orientation.normalized());
  for (int i = 0; i < 4; ++i) m.q[static_cast<std::size_t>(i)] = static_cast<float>(q(i));
  m.vx = m.vy = m.vz = kNaNf;  // mocap measures no velocity: unknown
  m.rollspeed = m.pitchspeed = m.yawspeed = kNaNf;
  // Upper triangle of the 6x6 pose covariance, row-major: the diagonal is at 0, 6, 11, 15, 18, 20.
  const float pv = static_cast<float>(config_.mocap_position_std_m * config_.mocap_position_std_m);
  const float av = static_cast<float>(config_.mocap_angle_std_rad * config_.mocap_angle_std_rad);
  m.pose_covariance.fill(0.0f);
  m.pose_covariance[0] = m.pose_covariance[6] = m.pose_covariance[11] = pv;
  m.pose_covariance[15] = m.pose_covariance[18] = m.pose_covariance[20] = av;
  m.velocity_covariance.fill(0.0f);
  m.velocity_covariance[0] = kNaNf;  // unknown
  m.frame_id = kFrameLocalNed;
  m.child_frame_id = kFrameBodyFrd;
  m.estimator_type = kEstimatorMocap;
  send(m);
  ++stats_.mocap_sent;
  return true;
}

// ---- state -------------------------------------------------------------------------------------

Time Link::to_osprey_time(std::int64_t autopilot_ns, Time now) const {
  if (!clock_synced_) return now;
  return std::min<Time>(autopilot_ns - clock_offset_ns_, now);
}

void Link::status(msg::VehicleStatus& out, Time now) const {
  out.stamp = now;
  out.connected = connected_;
  out.armed = armed();
  out.offboard = offboard();
  out.custom_mode = heartbeat_.custom_mode;
  out.system_status = heartbeat_.system_status;
  out.landed_state = landed_state_;
  out.engage_state = engage_state_;
  out.last_command = last_command_.command;
  out.last_result = last_command_.result;
  out.commands_refused = static_cast<std::int64_t>(stats_.commands_refused + stats_.commands_timed_out);
  out.link_losses = static_cast<std::int64_t>(stats_.link_losses);
  out.clock_synced = clock_synced_;
  out.clock_offset_s = to_seconds(clock_offset_ns_);
  out.heartbeat_age_s = last_heartbeat_ < 0 ? -1.0 : to_seconds(now - last_heartbeat_);
}

std::uint64_t Link::received_count(std::uint32_t message_id) const {
  const auto& table = common_messages();
  const MessageInfo* info = find_message(table.data(), table.size(), message_id);
  return info ? received_[static_cast<std::size_t>(info - table.data())] : 0;
}

bool Link::take_imu(msg::Imu& out) {
  if (!imu_fresh_) return false;
  out = imu_;
  imu_fresh_ = false;
  return true;
}

bool Link::take_pose(msg::Pose& out) {
  if (!pose_fresh_) return false;
  out = pose_;
  pose_fresh_ = false;
  return true;
}

bool Link::take_battery(msg::VehicleBattery& out) {
  if (!battery_fresh_) return false;
  out = battery_;
  battery_fresh_ = false;
  return true;
}

}  // namespace osprey::mavlink::px4
