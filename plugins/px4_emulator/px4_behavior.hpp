// What the emulator does as PX4 on the MAVLink link, without I/O or a clock of its own: modes and
// arming (commander), the offboard proof-of-life rule and the offboard-loss failsafe, commands
// and their COMMAND_ACKs, TIMESYNC, message intervals and the telemetry streams (mavlink module),
// the battery, the landed state, and the position controller of the modes in which it flies
// itself (navigator + position control, position_control.hpp). README.md lists the behaviours and
// where they differ from PX4.
//
// Driven with explicit time (the autopilot's boot time [ns]): handle() every received frame,
// update() once per control step with the vehicle's estimate; the frames it sends go to a
// FrameSink as they are encoded. setpoint() says what the control core follows. Frames are PX4's:
// NED / FRD (osprey/geometry/px4_frames.hpp converts the plant's state before it gets here).
// Nothing allocates after construction.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "autopilot_control.hpp"
#include "osprey/mavlink/encoder.hpp"
#include "osprey/mavlink/frame.hpp"
#include "osprey/mavlink/messages.hpp"
#include "osprey/mavlink/px4.hpp"
#include "position_control.hpp"

namespace osprey::px4_emulator {

/// Where the encoded frames go (the transport in the plugin, a parser in the tests).
class FrameSink {
 public:
  virtual void send(std::span<const std::uint8_t> frame) = 0;
  /// Every STATUSTEXT the autopilot sends (mode changes, refusals, failsafes), as text: the
  /// emulator's log shows what a PX4 console would.
  virtual void statustext_sent(mavlink::px4::Severity /*severity*/, std::string_view /*text*/) {}

 protected:
  ~FrameSink() = default;
};

/// COM_OBL_RC_ACT, the subset emulated: 5 Hold (AUTO.LOITER) or 4 Land (AUTO.LAND).
enum class OffboardLossAction { Hold, Land };

/// The streams, in a fixed order (index into Px4Config::intervals_us).
enum class Stream : std::uint8_t {
  Heartbeat,
  SysStatus,
  BatteryStatus,
  ExtendedSysState,
  AttitudeQuaternion,
  LocalPositionNed,
  Odometry,
  HighresImu,
  AttitudeTarget,
  Count,
};
inline constexpr std::size_t kStreamCount = static_cast<std::size_t>(Stream::Count);
/// The MAVLink message id of a stream.
std::uint32_t stream_message_id(Stream s);

struct BatteryConfig {
  int cells = 4;
  double cell_full_v = 4.2, cell_empty_v = 3.5;  ///< [V] per cell at 100 % and 0 %
  double capacity_mah = 5000.0;
  double idle_current_a = 0.5;    ///< disarmed
  double hover_current_a = 15.0;  ///< armed at the hover thrust; scales with thrust^1.5
};

struct Px4Config {
  std::uint8_t system_id = 1;
  std::uint8_t component_id = 1;
  double offboard_loss_timeout_s = 1.0;  ///< COM_OF_LOSS_T
  OffboardLossAction loss_action = OffboardLossAction::Hold;
  std::string refuse_arm;            ///< non-empty: arming is denied with this reason
  std::string refuse_offboard;       ///< non-empty: switching to offboard is denied with this reason
  double land_speed = 0.7;           ///< MPC_LAND_SPEED [m/s]
  double disarm_preflight_s = 10.0;  ///< COM_DISARM_PRFLT: disarm when armed this long without takeoff; 0 off
  double takeoff_height = 0.15;      ///< climbed this much above the arming point: in the air [m]
  /// Default interval per stream [us] (-1: off), Stream order.
  std::array<std::int64_t, kStreamCount> intervals_us{1'000'000, 1'000'000, 1'000'000, 1'000'000, 20'000,
                                                      33'333,    33'333,    20'000,    100'000};
  BatteryConfig battery;
  /// The control core's attitude P gains (AutopilotGains::attitude_p): body-rate setpoints are
  /// turned into an attitude ahead of the estimate by rate / P.
  Eigen::Vector3d attitude_p = AutopilotGains{}.attitude_p;
};

/// The autopilot's estimate (here: the simulator's truth, converted), PX4 frames.
struct VehicleEstimate {
  Eigen::Vector3d position_ned = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_ned = Eigen::Vector3d::Zero();
  Eigen::Vector4d q = Eigen::Vector4d(1.0, 0.0, 0.0, 0.0);  ///< LOCAL_NED <- BODY_FRD (w, x, y, z)
  Eigen::Vector3d rates_frd = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_frd = Eigen::Vector3d::Zero();        ///< body velocity (ODOMETRY)
  Eigen::Vector3d accel_frd = Eigen::Vector3d(0.0, 0.0, -9.81);  ///< specific force (HIGHRES_IMU)
  Eigen::Vector3d gyro_frd = Eigen::Vector3d::Zero();            ///< measured rates (HIGHRES_IMU)
  /// When the IMU sample was taken, on the boot clock [ns] (HIGHRES_IMU.time_usec, as PX4 stamps
  /// the sample, not the send); -1: unknown, the send time.
  std::int64_t imu_time_ns = -1;
};

/// What the emulator counted (the plugin reports them).
struct Px4Counters {
  std::uint64_t frames = 0;
  std::uint64_t commands = 0;
  std::uint64_t setpoints = 0;          ///< SET_ATTITUDE_TARGET counted as the offboard signal
  std::uint64_t setpoints_ignored = 0;  ///< refused (target, zero q, rates without roll/pitch)
  std::uint64_t odometry = 0;           ///< ODOMETRY from the companion accepted
  std::uint64_t odometry_refused = 0;   ///< wrong frames
  std::uint64_t timesync = 0;
  std::uint64_t failsafes = 0;
  std::array<std::uint64_t, kStreamCount> sent{};  ///< frames per stream
};

class Px4Behavior {
 public:
  /// `position` is the controller of the modes PX4 flies itself.
  Px4Behavior(const Px4Config& config, const PositionControl& position, FrameSink& sink);

  /// One received frame at boot time `now` [ns] (frames of another target are ignored as PX4 does).
  void handle(const mavlink::Frame& frame, std::int64_t now);
  /// Mode logic, failsafes, landing, battery, and the streams due at `now`. `thrust` is the
  /// collective the control core last applied (battery current).
  void update(std::int64_t now, const VehicleEstimate& estimate, double dt);
  /// The attitude + thrust the control core follows now, or nothing when disarmed (motors stopped).
  /// `dt` [s] is the control period (the hold controller's integral).
  std::optional<AttitudeThrustSetpoint> setpoint(const VehicleEstimate& estimate, double dt);

  bool armed() const { return armed_; }
  std::uint32_t custom_mode() const { return custom_mode_; }
  mavlink::px4::LandedState landed_state() const { return landed_state_; }
  bool failsafe() const { return failsafe_; }
  /// The last complete offboard setpoint (attitude, yaw rate, thrust) received.
  const AttitudeThrustSetpoint& offboard_setpoint() const { return offboard_sp_; }
  /// Whether the offboard signal passes the proof-of-life rule at `now`.
  bool offboard_signal_ok(std::int64_t now) const;
  const Px4Counters& counters() const { return counters_; }
  /// The current interval of a stream [us] (-1 off).
  std::int64_t interval_us(Stream s) const { return intervals_[static_cast<std::size_t>(s)]; }
  double battery_remaining() const { return battery_remaining_; }
  /// The latest ODOMETRY from the companion (NED position), if any.
  const std::optional<Eigen::Vector3d>& mocap_position() const { return mocap_position_; }

 private:
  void on_command(const mavlink::CommandLong& c, std::uint8_t sys, std::uint8_t comp, std::int64_t now);
  mavlink::px4::Result arm(bool arm, bool force, std::int64_t now);
  mavlink::px4::Result set_mode(float base_mode, float main, float sub, std::int64_t now);
  mavlink::px4::Result set_interval(float message_id, float interval_us);
  void on_setpoint(const mavlink::SetAttitudeTarget& m, std::int64_t now);
  void enter(std::uint32_t mode);
  void disarm(const char* why);
  void emit(Stream s, std::int64_t now);
  /// One STATUSTEXT of `text` followed by `more` (cut at 50 characters), without allocating.
  void statustext(mavlink::px4::Severity severity, std::string_view text, std::string_view more = {});
  template <class M>
  void send(const M& message) {
    const std::size_t n = encoder_.encode(message, buffer_);
    sink_.send(std::span<const std::uint8_t>(buffer_.data(), n));
  }
  static std::optional<Stream> stream_of(std::uint32_t message_id);

  Px4Config config_;
  PositionControl position_;
  FrameSink& sink_;
  mavlink::Encoder encoder_;
  std::array<std::uint8_t, mavlink::kMaxFrameLength> buffer_{};

  bool armed_ = false;
  std::uint32_t custom_mode_;
  bool failsafe_ = false;
  mavlink::px4::LandedState landed_state_ = mavlink::px4::LandedState::OnGround;
  std::int64_t armed_at_ = 0;
  double armed_altitude_ = 0.0;    ///< NED z when armed
  std::int64_t still_since_ = -1;  ///< AUTO.LAND: since when the vehicle has not been descending

  // offboard signal
  std::int64_t last_setpoint_ = -1;
  std::int64_t stream_start_ = -1;
  AttitudeThrustSetpoint offboard_sp_;
  std::uint8_t offboard_type_mask_ = 0;
  bool offboard_rates_ = false;  ///< the last setpoint gave body rates (integrated into an attitude)
  Eigen::Vector3d offboard_rates_frd_ = Eigen::Vector3d::Zero();

  // hold / land
  Eigen::Vector3d hold_position_ = Eigen::Vector3d::Zero();
  double hold_yaw_ = 0.0;

  AttitudeThrustSetpoint applied_;  ///< echoed in ATTITUDE_TARGET
  std::uint8_t applied_mask_ = 0;
  double applied_thrust_ = 0.0;

  std::array<std::int64_t, kStreamCount> intervals_{};
  std::array<std::int64_t, kStreamCount> next_due_{};
  VehicleEstimate estimate_;
  std::int64_t now_ = 0;

  double battery_remaining_ = 1.0;
  double battery_current_ = 0.0;
  double consumed_mah_ = 0.0;
  std::optional<Eigen::Vector3d> mocap_position_;
  Px4Counters counters_;
};

}  // namespace osprey::px4_emulator
