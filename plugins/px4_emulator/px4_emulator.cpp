// px4_emulator: a PX4 autopilot as a test double (issue 14), in the simulator's process between
// the MuJoCo plant and the network. It speaks MAVLink over UDP as PX4 SITL does (the shared codec,
// osprey/mavlink/, and transport, osprey/transport/), behaves as PX4 for what the px4 driver uses
// (px4_behavior.hpp: modes, arming, offboard rules and failsafe, commands, TIMESYNC, telemetry)
// and closes its own attitude and rate loops and mixer on the plant (autopilot_control.hpp). The
// plant's truth stands in for PX4's EKF. See README.md, with where it differs from PX4.
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include "autopilot_control.hpp"
#include "osprey/families/node_families.hpp"
#include "osprey/format.hpp"
#include "osprey/geometry/lie.hpp"
#include "osprey/geometry/px4_frames.hpp"
#include "osprey/mavlink/parser.hpp"
#include "osprey/messages/actuators.hpp"
#include "osprey/messages/imu.hpp"
#include "osprey/messages/state.hpp"
#include "osprey/multibody/model.hpp"
#include "osprey/multibody/model_param.hpp"
#include "osprey/multibody/thrust_curve.hpp"
#include "osprey/plugin.hpp"
#include "osprey/state_view.hpp"
#include "osprey/transport/byte_transport.hpp"
#include "osprey/transport/pty.hpp"
#include "osprey/transport/udp.hpp"
#include "position_control.hpp"
#include "px4_behavior.hpp"

namespace {

namespace mb = osprey::multibody;
namespace emu = osprey::px4_emulator;
namespace frames = osprey::geometry::px4;
using osprey::InputError;
using osprey::Time;

/// Datagrams read per step at most (the rest waits for the next step: step() stays bounded).
constexpr int kMaxDatagramsPerStep = 64;

[[noreturn]] void reject(const osprey::Params& p, const std::string& name, const std::string& what) {
  throw InputError(p.where(name), "parameter '" + name + "': " + what);
}

class Px4Emulator final : public osprey::HardwareDriver, private emu::FrameSink {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "px4_emulator";
    d.version = "1.0.0";
    d.description =
        "PX4 autopilot emulator: MAVLink over UDP as PX4 SITL (HEARTBEAT with PX4 custom modes, arming, offboard "
        "proof of life and loss failsafe, COMMAND_ACK, TIMESYNC, telemetry at the requested rates), its own "
        "attitude/rate loops and mixer on the simulated plant; truth in place of the EKF";
    d.default_rate_hz = 500.0;
    d.params = {
        ParamSpec::path("model").describe("model YAML of the vehicle (thrust curve, allocation, mass, inertia)"),
        ParamSpec::string("url", std::string("udp://127.0.0.1:14580?remote=127.0.0.1:14540"))
            .describe(
                "MAVLink transport (osprey/transport): PX4 SITL's ports by default; replies go to the last sender"),
        ParamSpec::integer("system_id", 1).range(1, 255).describe("MAVLink system id of the autopilot"),
        ParamSpec::integer("component_id", 1).range(1, 255).describe("MAVLink component id (1: autopilot)"),
        ParamSpec::real("gravity", 9.81).range(0, 100).describe("[m/s^2] (the hold controller's weight)"),
        ParamSpec::real("offboard_loss_timeout", 1.0)
            .range(0, 60)
            .describe("COM_OF_LOSS_T: offboard setpoints missing this long trigger the failsafe [s]"),
        ParamSpec::string("offboard_loss_action", std::string("hold"))
            .one_of({"hold", "land"})
            .describe("COM_OBL_RC_ACT: hold (AUTO.LOITER, 5) or land (AUTO.LAND, 4); offboard does not re-engage"),
        ParamSpec::string("refuse_arm", std::string(""))
            .describe("non-empty: arming is denied (COMMAND_ACK DENIED, STATUSTEXT 'Arming denied: <this>')"),
        ParamSpec::string("refuse_offboard", std::string(""))
            .describe("non-empty: offboard is denied (DENIED, STATUSTEXT 'Switching to Offboard denied: <this>')"),
        ParamSpec::real("land_speed", 0.7).range(0.05, 5).describe("MPC_LAND_SPEED: AUTO.LAND's descent [m/s]"),
        ParamSpec::real("disarm_preflight", 10.0)
            .range(0, 600)
            .describe("COM_DISARM_PRFLT: armed this long without taking off disarms [s]; 0: never"),
        ParamSpec::real("attitude_rate", 50.0)
            .range(0, 1000)
            .describe("default ATTITUDE_QUATERNION rate [Hz]; 0: off (SET_MESSAGE_INTERVAL changes it)"),
        ParamSpec::real("position_rate", 30.0)
            .range(0, 1000)
            .describe("default LOCAL_POSITION_NED and ODOMETRY rate [Hz]; 0: off"),
        ParamSpec::real("imu_rate", 50.0).range(0, 1000).describe("default HIGHRES_IMU rate [Hz]; 0: off"),
        ParamSpec::real("status_rate", 1.0)
            .range(0, 1000)
            .describe("default SYS_STATUS, BATTERY_STATUS, EXTENDED_SYS_STATE rate [Hz]; 0: off"),
        ParamSpec::real("attitude_target_rate", 10.0)
            .range(0, 1000)
            .describe("default ATTITUDE_TARGET (the setpoint followed) rate [Hz]; 0: off"),
        ParamSpec::boolean("stop_when_landed", false)
            .describe("end the run 3 s after the vehicle, having flown, is on the ground and disarmed (a SITL flight's "
                      "vehicle process ends with the flight)"),
        ParamSpec::integer("battery_cells", 4).range(1, 10).describe("cells in series"),
        ParamSpec::real("battery_capacity", 5000.0).range(1, 1e6).describe("[mAh]"),
        ParamSpec::real("battery_hover_current", 15.0)
            .range(0, 1000)
            .describe("current at the hover thrust [A] (scales with thrust^1.5; 0.5 A idle)"),
    };
    d.reports = {
        {"frames_received", "MAVLink frames received"},
        {"frames_refused", "frames the parser refused (bad CRC, unknown id, truncated, ...)"},
        {"commands", "COMMAND_LONG and SET_MODE handled"},
        {"setpoints", "SET_ATTITUDE_TARGET counted as the offboard signal"},
        {"odometry_received", "ODOMETRY (mocap) frames accepted from the companion"},
        {"timesync_replies", "TIMESYNC requests answered"},
        {"failsafes", "offboard-loss failsafes"},
        {"final_mode", "PX4 mode at the end (OFFBOARD, AUTO.LOITER, AUTO.LAND)"},
        {"armed", "armed at the end"},
        {"landed_state", "MAV_LANDED_STATE name at the end"},
        {"writes_dropped", "frames the transport could not send"},
        {"serial_device", "url pty: the pseudo-terminal the driver opens as its serial port"},
        {"boot_time_s", "the executor's time at which the boot clock started (time_boot_ms 0, TIMESYNC tc1 0) [s]"},
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    const double g = p.get_double("gravity");
    model_.emplace(mb::model_from_param(p, Eigen::Vector3d(0, 0, -g)));
    try {
      control_.emplace(*model_);
    } catch (const std::invalid_argument& e) {
      reject(p, "model", e.what());
    }
    url_ = p.get_string("url");
    if (url_.rfind("udp://", 0) != 0 && url_.rfind("serial://", 0) != 0 && url_ != "pty")
      reject(p, "url", "expected udp://HOST:PORT[?remote=HOST:PORT], serial://DEVICE:BAUD or pty, got '" + url_ + "'");
    if (url_.rfind("udp://", 0) == 0) {
      try {
        osprey::transport::parse_udp_url(url_);  // checked now; the socket opens at activation
      } catch (const InputError& e) {
        reject(p, "url", e.what());
      }
    }

    emu::Px4Config c;
    c.system_id = static_cast<std::uint8_t>(p.get_int("system_id"));
    c.component_id = static_cast<std::uint8_t>(p.get_int("component_id"));
    c.offboard_loss_timeout_s = p.get_double("offboard_loss_timeout");
    c.loss_action =
        p.get_string("offboard_loss_action") == "land" ? emu::OffboardLossAction::Land : emu::OffboardLossAction::Hold;
    c.refuse_arm = p.get_string("refuse_arm");
    c.refuse_offboard = p.get_string("refuse_offboard");
    c.land_speed = p.get_double("land_speed");
    c.disarm_preflight_s = p.get_double("disarm_preflight");
    const auto interval = [&](const char* name) -> std::int64_t {
      const double hz = p.get_double(name);
      return hz > 0 ? static_cast<std::int64_t>(std::llround(1e6 / hz)) : -1;
    };
    using S = emu::Stream;
    const auto at = [&](S s) -> std::int64_t& { return c.intervals_us[static_cast<std::size_t>(s)]; };
    at(S::Heartbeat) = 1'000'000;
    at(S::SysStatus) = at(S::BatteryStatus) = at(S::ExtendedSysState) = interval("status_rate");
    at(S::AttitudeQuaternion) = interval("attitude_rate");
    at(S::LocalPositionNed) = at(S::Odometry) = interval("position_rate");
    at(S::HighresImu) = interval("imu_rate");
    at(S::AttitudeTarget) = interval("attitude_target_rate");
    c.battery.cells = static_cast<int>(p.get_int("battery_cells"));
    c.battery.capacity_mah = p.get_double("battery_capacity");
    c.battery.hover_current_a = p.get_double("battery_hover_current");
    c.attitude_p = control_->gains().attitude_p;

    const emu::PositionControl position(model_->total_mass(), g, control_->thrust_curve());
    behavior_.emplace(c, position, static_cast<emu::FrameSink&>(*this));
    dt_ = 1.0 / context().rate_hz();
    stop_when_landed_ = p.get_bool("stop_when_landed");
    command_.speeds_squared = Eigen::VectorXd::Zero(model_->num_rotors());
  }

  void DoActivate() override {
    if (url_ == "pty") {
      // An emulated serial port: the driver opens serial://<slave>:BAUD.
      auto pty = std::make_unique<osprey::transport::PtyTransport>();
      serial_device_ = pty->slave_path();
      osprey::transport::announce_slave(*pty, context(), "PX4 emulator");
      transport_ = std::move(pty);
    } else {
      transport_ = osprey::transport::open_transport(url_);
    }
    log().info("PX4 emulator on " + transport_->url());
  }

  void DoStep(Time t) override {
    read_plant();
    if (!estimate_ready_) {
      // Booting: like PX4 before its estimator has aligned, no telemetry (and no attitude of
      // identity that a companion could take for the vehicle's) until the plant's first state.
      command_.speeds_squared.setZero();
      command_.stamp = t;
      rotor_command_.publish(command_);
      return;
    }
    if (!booted_) {  // the boot clock starts at the first step with a state, so no time is negative
      boot_ = t;
      booted_ = true;
    }
    receive();
    const std::int64_t now = t - boot_;
    if (have_imu_) estimate_.imu_time_ns = std::max<std::int64_t>(0, imu_stamp_ - boot_);  // the sample's time
    behavior_->update(now, estimate_, dt_);
    const auto sp = behavior_->setpoint(estimate_, dt_);
    if (sp) {
      if (!was_armed_ || behavior_->landed_state() == osprey::mavlink::px4::LandedState::OnGround)
        control_->reset();  // arming; and no integration while on the ground, as PX4
      emu::VehicleAttitude attitude;
      attitude.q = estimate_.q;
      attitude.rates = estimate_.rates_frd;
      command_.speeds_squared = control_->step(attitude, *sp, dt_).speeds_squared;
    } else {
      command_.speeds_squared.setZero();  // disarmed: motors stopped (the plant clamps to min_speed)
    }
    was_armed_ = behavior_->armed();
    if (behavior_->landed_state() == osprey::mavlink::px4::LandedState::InAir) has_flown_ = true;
    // The run ends a few seconds after the landing: the companion hears the disarmed HEARTBEAT
    // (1 Hz) before the simulated vehicle, its motion capture with it, goes away.
    const bool landed =
        has_flown_ && !was_armed_ && behavior_->landed_state() == osprey::mavlink::px4::LandedState::OnGround;
    if (!landed) landed_at_ = -1;
    if (stop_when_landed_ && landed && !stop_requested_) {
      if (landed_at_ < 0) {
        landed_at_ = t;
        log().info("the vehicle flew, landed and disarmed: the run ends in " +
                   osprey::format_significant(kStopLinger_s, 2) + " s (stop_when_landed)");
      } else if (osprey::to_seconds(t - landed_at_) >= kStopLinger_s) {
        stop_requested_ = true;
        context().request_stop(true, "px4_emulator: the vehicle landed and disarmed after its flight");
      }
    }
    command_.stamp = t;
    rotor_command_.publish(command_);
  }

  void DoDeactivate() override {
    if (!behavior_) return;
    namespace px4 = osprey::mavlink::px4;
    const emu::Px4Counters& k = behavior_->counters();
    auto& c = context();
    c.report("frames_received", osprey::Value::from_int(static_cast<std::int64_t>(k.frames)));
    c.report("frames_refused", osprey::Value::from_int(static_cast<std::int64_t>(parser_.stats().refused_frames())));
    c.report("commands", osprey::Value::from_int(static_cast<std::int64_t>(k.commands)));
    c.report("setpoints", osprey::Value::from_int(static_cast<std::int64_t>(k.setpoints)));
    c.report("odometry_received", osprey::Value::from_int(static_cast<std::int64_t>(k.odometry)));
    c.report("timesync_replies", osprey::Value::from_int(static_cast<std::int64_t>(k.timesync)));
    c.report("failsafes", osprey::Value::from_int(static_cast<std::int64_t>(k.failsafes)));
    c.report("final_mode", osprey::Value::from_string(px4::mode_name(behavior_->custom_mode())));
    c.report("armed", osprey::Value::from_bool(behavior_->armed()));
    c.report("landed_state",
             osprey::Value::from_string(px4::landed_state_name(static_cast<std::uint8_t>(behavior_->landed_state()))));
    if (booted_) c.report("boot_time_s", osprey::Value::from_double(osprey::to_seconds(boot_)));
    if (!serial_device_.empty()) c.report("serial_device", osprey::Value::from_string(serial_device_));
    if (transport_)
      c.report("writes_dropped",
               osprey::Value::from_int(static_cast<std::int64_t>(transport_->stats().writes_dropped)));
    transport_.reset();
  }

 private:
  void send(std::span<const std::uint8_t> frame) override {
    if (transport_) transport_->write(frame);
  }
  /// The autopilot's messages in the log (an event each, not per step: the logger is asynchronous).
  void statustext_sent(osprey::mavlink::px4::Severity severity, std::string_view text) override {
    const std::string line = "STATUSTEXT: " + std::string(text);
    if (severity <= osprey::mavlink::px4::Severity::Warning)
      log().warn(line);
    else
      log().info(line);
  }

  /// The plant's truth as PX4's estimate, and its IMU as PX4's sensors (FLU/ENU -> FRD/NED).
  void read_plant() {
    if (const auto s = truth_.latest(); s && s->x.size() >= 13) {
      estimate_ready_ = true;
      const osprey::ConstStateView v(s->x);
      const Eigen::Vector3d p = v.position();
      const Eigen::Vector4d q = v.quaternion();
      const Eigen::Vector3d omega = v.angular_velocity(), nu = v.linear_velocity();
      const frames::Odometry o = frames::odometry_from_state(p, q, omega, nu);
      estimate_.position_ned = o.position_ned;
      estimate_.q = o.q_ned_frd;
      estimate_.rates_frd = o.angular_velocity_frd;
      estimate_.velocity_frd = o.velocity_frd;
      const osprey::geometry::Matrix3 R = osprey::geometry::rotation_from_wxyz(q[0], q[1], q[2], q[3]);
      estimate_.velocity_ned = frames::ned_from_enu(R * nu);
      if (!have_imu_) {
        estimate_.gyro_frd = estimate_.rates_frd;
        estimate_.accel_frd = frames::frd_from_flu(R.transpose() * Eigen::Vector3d(0, 0, 9.81));
      }
    }
    if (const auto imu = imu_.latest()) {
      have_imu_ = true;
      imu_stamp_ = imu->stamp;
      estimate_.gyro_frd = frames::frd_from_flu(imu->angular_velocity);
      estimate_.accel_frd = frames::frd_from_flu(imu->linear_acceleration);
    }
  }

  /// Every datagram waiting (at most kMaxDatagramsPerStep), each frame handed over at the time it
  /// is read (TIMESYNC answers with the clock at that moment).
  void receive() {
    for (int k = 0; k < kMaxDatagramsPerStep; ++k) {
      const std::size_t n = transport_->read(rx_);
      if (n == 0) break;
      std::span<const std::uint8_t> input(rx_.data(), n);
      while (const osprey::mavlink::Frame* f = parser_.next(input)) behavior_->handle(*f, boot_time());
      if (transport_->message_boundaries())
        while (const osprey::mavlink::Frame* f = parser_.finish()) behavior_->handle(*f, boot_time());
    }
  }

  /// The autopilot's boot time now [ns] (the executor's clock since the first step).
  std::int64_t boot_time() const { return std::max<std::int64_t>(0, context().now() - boot_); }

  osprey::InputPort<osprey::msg::MultibodyState> truth_{
      *this, "truth_state", "the plant's ground truth (the estimate PX4's EKF would give)", osprey::Need::Required};
  osprey::InputPort<osprey::msg::Imu> imu_{*this, "imu", "the plant's IMU (HIGHRES_IMU); without it: from the truth"};
  osprey::OutputPort<osprey::msg::RotorCommand> rotor_command_{
      *this, "rotor_command", "rotor speeds squared from the mixer, model order; zero while disarmed"};

  std::optional<mb::Model> model_;
  std::optional<emu::AutopilotControl> control_;
  std::optional<emu::Px4Behavior> behavior_;
  std::string url_;
  std::string serial_device_;
  std::unique_ptr<osprey::transport::ByteTransport> transport_;
  osprey::mavlink::Parser parser_;
  std::array<std::uint8_t, 2048> rx_{};
  emu::VehicleEstimate estimate_;
  bool have_imu_ = false;
  Time imu_stamp_ = 0;           // the plant's IMU sample time (executor clock)
  bool estimate_ready_ = false;  // the plant's first state arrived
  bool was_armed_ = false;
  bool stop_when_landed_ = false, has_flown_ = false, stop_requested_ = false;
  Time landed_at_ = -1;
  static constexpr double kStopLinger_s = 3.0;
  double dt_ = 0.002;
  Time boot_ = 0;
  bool booted_ = false;
  osprey::msg::RotorCommand command_;
};

}  // namespace

OSPREY_PLUGIN(Px4Emulator)
