// The companion side of a PX4 link over MAVLink (issue 14): the protocol logic of the px4 driver
// (plugins/px4/) and of `osprey px4 status|listen`, separate from both so that it is tested
// against a scripted autopilot with time driven explicitly (tests/unit/px4_link_test.cpp).
//
// What it does (facts: PX4 offboard documentation, MAVLink common dialect):
//   - sends the companion HEARTBEAT every heartbeat_period (type ONBOARD_CONTROLLER, autopilot
//     INVALID, component 191 by default);
//   - watches the autopilot's HEARTBEAT: connected, armed, custom mode, system status; no
//     HEARTBEAT for heartbeat_timeout is a link loss (counted, an event, commands abandoned, an
//     engagement ended);
//   - on every (re)connection asks for the telemetry rates with MAV_CMD_SET_MESSAGE_INTERVAL;
//   - commands (COMMAND_LONG) one at a time, each waiting for its COMMAND_ACK, resent with an
//     incremented confirmation after command_timeout, at most 1 + command_retries times; a refused
//     or timed-out command is an event with PX4's MAV_RESULT and the STATUSTEXT that came with it;
//   - TIMESYNC: requests every timesync_period; the offset (autopilot - osprey clock) is the one of
//     the sample with the smallest round trip among the last kTimesyncWindow (a min-RTT filter: the
//     smallest round trip is the least disturbed by queueing); a reply's arrival is its UDP
//     datagram's kernel receive stamp (the owner polls once a step: a reply read a step late would
//     bias the midpoint by half a period), the read time on serial; answers the autopilot's requests;
//   - the offboard engagement PX4 documents: setpoints streamed faster than 2 Hz for more than 1 s
//     before DO_SET_MODE OFFBOARD (176, custom main mode 6), then ARM (400); see Link::EngageState;
//   - SET_ATTITUDE_TARGET from msg::VehicleAttitudeSetpoint and ODOMETRY (estimator MOCAP) from the
//     mocap msg::Pose, in PX4's frames (osprey/geometry/px4_frames.hpp, docs/frames.md);
//   - telemetry to osprey messages stamped on osprey's clock (HIGHRES_IMU -> msg::Imu,
//     ATTITUDE_QUATERNION + LOCAL_POSITION_NED -> msg::Pose, SYS_STATUS / BATTERY_STATUS ->
//     msg::VehicleBattery, HEARTBEAT / EXTENDED_SYS_STATE -> msg::VehicleStatus).
//
// The MAVLink codec underneath is osprey's own (osprey/mavlink/, written by hand: Debian packages no
// MAVLink library). Nothing here blocks or allocates after construction: poll() reads what the
// non-blocking transport has now (at most max_reads_per_poll datagrams or reads), update() sends
// what is due. There is no thread; the owner calls both from its step.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "osprey/mavlink/encoder.hpp"
#include "osprey/mavlink/parser.hpp"
#include "osprey/mavlink/px4.hpp"
#include "osprey/messages/attitude_setpoint.hpp"
#include "osprey/messages/autopilot.hpp"
#include "osprey/messages/imu.hpp"
#include "osprey/messages/pose.hpp"
#include "osprey/time.hpp"
#include "osprey/transport/byte_transport.hpp"

namespace osprey::mavlink::px4 {

/// One telemetry message and the rate [Hz] to ask for (0: ask the autopilot to stop it).
struct MessageRate {
  std::uint16_t message_id = 0;
  double rate_hz = 0.0;
};

/// The telemetry the driver asks for by default: what its outputs are made of.
std::vector<MessageRate> default_message_rates();

struct LinkConfig {
  std::uint8_t system_id = 1;                            ///< ours: the vehicle's system id
  std::uint8_t component_id = kCompOnboardComputer;      ///< ours: 191
  std::uint8_t heartbeat_type = kTypeOnboardController;  ///< MAV_TYPE in our HEARTBEAT
  std::uint8_t target_system = 0;                        ///< the autopilot's; 0: the first one heard
  std::uint8_t target_component = kCompAutopilot;
  Time heartbeat_period = kNanosecondsPerSecond;           ///< ours, 1 Hz
  Time heartbeat_timeout = 3 * kNanosecondsPerSecond / 2;  ///< link loss after this without one
  Time command_timeout = kNanosecondsPerSecond / 2;        ///< per attempt
  int command_retries = 3;                                 ///< resends after the first attempt
  Time timesync_period = kNanosecondsPerSecond;            ///< between TIMESYNC requests
  Time timesync_max_rtt = kNanosecondsPerSecond / 5;       ///< longer round trips are discarded
  Time setpoint_proof = kNanosecondsPerSecond;             ///< stream this long before OFFBOARD
  Time setpoint_max_gap = kNanosecondsPerSecond / 2;       ///< a longer gap restarts the stream (2 Hz)
  Time statustext_grace = kNanosecondsPerSecond / 5;       ///< wait for the text of a refusal
  bool send_body_rates = true;          ///< SET_ATTITUDE_TARGET with the body-rate feed-forward (else ignored)
  double mocap_position_std_m = 0.005;  ///< ODOMETRY pose covariance: position standard deviation
  double mocap_angle_std_rad = 0.01;    ///< and attitude
  std::vector<MessageRate> message_rates = default_message_rates();  ///< SET_MESSAGE_INTERVAL on connect
  std::optional<SigningKey> signing_key;                             ///< sign what we send and require signed frames
  std::size_t max_reads_per_poll = 64;
};

/// What the link counted since it was created.
struct LinkStats {
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_received = 0;  ///< from the autopilot's system (all systems: parser().stats())
  std::uint64_t frames_ignored = 0;   ///< from other systems
  std::uint64_t send_failures = 0;    ///< frames the transport dropped
  std::uint64_t setpoints_sent = 0;
  std::uint64_t setpoints_invalid = 0;  ///< non-finite or zero quaternion, non-finite thrust: not sent
  std::uint64_t mocap_sent = 0;
  std::uint64_t mocap_invalid = 0;
  std::uint64_t commands_sent = 0;  ///< COMMAND_LONG frames, resends included
  std::uint64_t commands_accepted = 0;
  std::uint64_t commands_refused = 0;    ///< an ACK other than ACCEPTED / IN_PROGRESS
  std::uint64_t commands_timed_out = 0;  ///< no ACK after every retry
  std::uint64_t commands_dropped = 0;    ///< the command queue was full
  std::uint64_t timesync_samples = 0;    ///< round trips used
  std::uint64_t timesync_discarded = 0;  ///< round trips longer than timesync_max_rtt
  std::uint64_t link_losses = 0;
};

/// The autopilot as its HEARTBEAT describes it.
struct AutopilotIdentity {
  std::uint8_t system_id = 0, component_id = 0;
  std::uint8_t type = 0, autopilot = 0, mavlink_version = 0;
};

/// The outcome of one command.
struct CommandOutcome {
  std::uint16_t command = 0;  ///< MAV_CMD, 0 none yet
  int result = 0;             ///< MAV_RESULT, or msg::VehicleStatus::kResultTimeout
  int attempts = 0;
  std::array<char, 51> text{};  ///< the STATUSTEXT that came with a refusal ("" none)
  std::string_view text_view() const { return {text.data(), std::char_traits<char>::length(text.data())}; }
};

/// What happened, for the owner to log or print (called from poll() and update()).
struct LinkEvent {
  enum class Kind { Connected, LinkLost, CommandAccepted, CommandRefused, CommandTimedOut, StateChanged, StatusText };
  Kind kind = Kind::Connected;
  const CommandOutcome* command = nullptr;  ///< Command*
  int engage_state = 0;                     ///< StateChanged: the new state
  std::string_view text;                    ///< StatusText: the text
  int severity = 0;                         ///< StatusText: MAV_SEVERITY
};

class LinkEventSink {
 public:
  virtual ~LinkEventSink() = default;
  virtual void on_event(const LinkEvent& event) = 0;
};

class Link {
 public:
  /// The engagement (msg::VehicleStatus::kIdle ...). request_engage() leaves Idle, Failed or
  /// Disengaged for Streaming; Streaming -> SettingMode once setpoints have streamed for more than
  /// setpoint_proof with no gap over setpoint_max_gap and the autopilot is connected (straight to
  /// Arming when it already is in OFFBOARD); SettingMode -> Arming once DO_SET_MODE is accepted and
  /// the HEARTBEAT shows OFFBOARD; Arming -> Engaged once ARM is accepted and the HEARTBEAT shows
  /// armed; a refused or timed-out command, or an accepted one whose effect the HEARTBEAT does not
  /// show within heartbeat_timeout -> Failed; Engaged -> Disengaged when the autopilot leaves
  /// OFFBOARD, disarms or the link is lost (never re-engaged without a new request: a pilot who
  /// took over keeps the vehicle); disarm() and land() -> Idle.
  using EngageState = int;

  /// `transport` and `sink` (may be null) outlive the link.
  Link(transport::ByteTransport& transport, LinkConfig config, LinkEventSink* sink = nullptr);

  /// Reads and handles what the transport has now (never waits).
  void poll(Time now);
  /// Sends what is due at `now`: HEARTBEAT, TIMESYNC, commands and their resends; advances the
  /// engagement and the link watch.
  void update(Time now);

  /// SET_ATTITUDE_TARGET of `setpoint` (osprey frames) now; false (counted, not sent) when it is
  /// not finite or its quaternion is (near) zero, which PX4 would ignore.
  bool send_setpoint(const msg::VehicleAttitudeSetpoint& setpoint, Time now);
  /// ODOMETRY of the mocap pose (frame LOCAL_NED, child BODY_FRD, estimator MOCAP, velocities
  /// unknown); time_usec is the pose's stamp on osprey's clock (PX4 maps it with its own TIMESYNC).
  bool send_mocap(const msg::Pose& pose, Time now);

  void request_engage(Time now);
  void arm(Time now);
  void disarm(Time now, bool force = false);
  void land(Time now);
  /// DO_SET_MODE AUTO.LOITER: the autopilot holds where it is on its own estimate (the companion
  /// lost its state: the setpoints it would send are blind).
  void hold(Time now);
  /// COMMAND_LONG `command` with its retries; false when the queue is full (counted).
  bool queue_command(const CommandLong& command);

  // ---- state -------------------------------------------------------------------------------------
  bool connected() const { return connected_; }
  bool armed() const { return (heartbeat_.base_mode & kModeFlagSafetyArmed) != 0; }
  bool offboard() const { return main_mode(heartbeat_.custom_mode) == MainMode::Offboard; }
  const Heartbeat& autopilot_heartbeat() const { return heartbeat_; }
  const AutopilotIdentity& identity() const { return identity_; }
  EngageState engage_state() const { return engage_state_; }
  const CommandOutcome& last_command() const { return last_command_; }
  bool command_pending() const { return in_flight_ || queue_size_ > 0; }
  bool clock_synced() const { return clock_synced_; }
  /// Autopilot clock - osprey clock [ns] (0 before the first TIMESYNC round trip).
  std::int64_t clock_offset_ns() const { return clock_offset_ns_; }
  /// The round trip of the sample the offset comes from [ns].
  std::int64_t clock_offset_rtt_ns() const { return clock_offset_rtt_ns_; }
  /// osprey's time of an autopilot time [ns since its boot], not later than `now`; `now` before
  /// the clocks are synchronised.
  Time to_osprey_time(std::int64_t autopilot_ns, Time now) const;
  /// The status message of now.
  void status(msg::VehicleStatus& out, Time now) const;
  const LinkStats& stats() const { return stats_; }
  const Parser& parser() const { return parser_; }
  /// Frames received from the autopilot's system of message `id` (0 for an id not in the codec's table).
  std::uint64_t received_count(std::uint32_t message_id) const;

  // ---- telemetry: the latest of each kind since it was last taken --------------------------------
  bool take_imu(msg::Imu& out);
  bool take_pose(msg::Pose& out);  ///< on each ATTITUDE_QUATERNION, with the last LOCAL_POSITION_NED
  bool take_battery(msg::VehicleBattery& out);
  /// The last VehicleBattery made (whether taken or not).
  const msg::VehicleBattery& battery() const { return battery_; }
  int landed_state() const { return landed_state_; }

  /// Sends `message` now (counted); false when the transport dropped it.
  template <class M>
  bool send(const M& message) {
    const std::size_t n = encoder_.encode(message, std::span<std::uint8_t>(out_));
    ++stats_.frames_sent;
    if (transport_.write({out_.data(), n})) return true;
    ++stats_.send_failures;
    return false;
  }

  static constexpr std::size_t kTimesyncWindow = 8;
  static constexpr std::size_t kCommandQueue = 16;

 private:
  struct PendingCommand {
    CommandLong command;
    int attempts = 0;
    Time deadline = 0;
  };

  void handle(const Frame& frame, Time now);
  void on_heartbeat(const Frame& frame, const Heartbeat& hb, Time now);
  void on_ack(const CommandAck& ack, Time now);
  void on_timesync(const Frame& frame, const Timesync& ts, Time now);
  void on_statustext(const Statustext& st, Time now);
  void complete(int result, Time now);
  void report_outcome();
  void send_next_command(Time now);
  void lose_link();
  void set_state(EngageState state);
  void advance_engagement(Time now);
  void request_message_rates();
  void emit(const LinkEvent& event) {
    if (sink_) sink_->on_event(event);
  }

  transport::ByteTransport& transport_;
  LinkConfig config_;
  LinkEventSink* sink_;
  Encoder encoder_;
  Parser parser_;
  std::array<std::uint8_t, kMaxFrameLength> out_{};
  std::array<std::uint8_t, 2048> in_{};
  LinkStats stats_;

  // link watch
  bool connected_ = false;
  Time last_heartbeat_ = -1;
  Heartbeat heartbeat_;
  AutopilotIdentity identity_;
  std::uint8_t target_system_ = 0;
  Time next_heartbeat_ = 0;
  std::array<std::uint64_t, 16> received_{};

  // commands
  std::array<PendingCommand, kCommandQueue> queue_{};
  std::size_t queue_head_ = 0, queue_size_ = 0;
  bool in_flight_ = false;
  PendingCommand current_;
  Time current_first_sent_ = 0;
  CommandOutcome last_command_;
  bool outcome_waiting_text_ = false;  ///< a refusal held back for its STATUSTEXT
  Time outcome_report_at_ = 0;
  Statustext last_text_;
  Time last_text_time_ = -1;

  // clock
  Time next_timesync_ = 0;
  std::array<std::int64_t, 4> sent_ts1_{};
  std::size_t sent_ts1_next_ = 0;
  struct ClockSample {
    std::int64_t rtt = 0, offset = 0;
  };
  std::array<ClockSample, kTimesyncWindow> samples_{};
  std::size_t sample_count_ = 0, sample_next_ = 0;
  bool clock_synced_ = false;
  std::int64_t clock_offset_ns_ = 0;
  std::int64_t clock_offset_rtt_ns_ = 0;

  // engagement
  EngageState engage_state_ = msg::VehicleStatus::kIdle;
  Time stream_since_ = -1;
  Time last_setpoint_ = -1;
  Time state_since_ = 0;
  bool awaiting_ack_ = false;  ///< the engagement's command has not completed yet
  std::uint16_t engage_command_ = 0;

  // telemetry
  msg::Imu imu_;
  msg::Pose pose_;
  msg::VehicleBattery battery_;
  bool imu_fresh_ = false, pose_fresh_ = false, battery_fresh_ = false;
  int landed_state_ = 0;
};

}  // namespace osprey::mavlink::px4
