// px4: the hardware driver of a PX4 autopilot over MAVLink 2 (plugins/px4/README.md, issue 14).
//
// Glue only: the protocol (heartbeats, commands with ACK and retries, TIMESYNC, the offboard
// engagement, frame conversions) is osprey::mavlink::px4::Link (osprey/mavlink/px4_link.hpp) on
// osprey's hand-written MAVLink codec (osprey/mavlink/: Debian packages no MAVLink library), and
// the bytes go through a non-blocking osprey::transport (udp:// or serial://).
//
// No I/O thread: each step polls the transport (bounded reads, never waits), sends the newest
// controller setpoint and mocap pose, then what is due (heartbeat, TIMESYNC, commands). Buffers are
// preallocated and messages come from pools, so a step allocates nothing in steady state (a log
// line is written only on an event: link up or lost, a command's outcome, a state change).
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "osprey/families/node_families.hpp"
#include "osprey/format.hpp"
#include "osprey/mavlink/px4_link.hpp"
#include "osprey/mavlink/signing.hpp"
#include "osprey/message_pool.hpp"
#include "osprey/messages/attitude_setpoint.hpp"
#include "osprey/messages/autopilot.hpp"
#include "osprey/messages/imu.hpp"
#include "osprey/messages/pose.hpp"
#include "osprey/plugin.hpp"
#include "osprey/transport/byte_transport.hpp"
#include "osprey/transport/serial.hpp"
#include "osprey/transport/udp.hpp"

namespace {

namespace mav = osprey::mavlink;
namespace px4 = osprey::mavlink::px4;
using osprey::InputError;
using osprey::msg::VehicleCommand;
using osprey::msg::VehicleStatus;

const char* state_name(int s) {
  switch (s) {
    case VehicleStatus::kIdle: return "idle";
    case VehicleStatus::kStreaming: return "streaming";
    case VehicleStatus::kSettingMode: return "setting OFFBOARD";
    case VehicleStatus::kArming: return "arming";
    case VehicleStatus::kEngaged: return "engaged (armed, OFFBOARD)";
    case VehicleStatus::kFailed: return "failed";
    case VehicleStatus::kDisengaged: return "disengaged";
    default: return "unknown";
  }
}

std::string command_name(int command) {
  switch (command) {
    case px4::kCmdDoSetMode: return "DO_SET_MODE";
    case px4::kCmdComponentArmDisarm: return "COMPONENT_ARM_DISARM";
    case px4::kCmdSetMessageInterval: return "SET_MESSAGE_INTERVAL";
    case px4::kCmdNavLand: return "NAV_LAND";
    default: return "MAV_CMD " + std::to_string(command);
  }
}

/// The message id of a MAVLink message name of the codec's table, or nothing.
std::optional<std::uint16_t> message_id(std::string_view name) {
  for (const mav::MessageInfo& info : mav::common_messages())
    if (info.name == name) return static_cast<std::uint16_t>(info.id);
  return std::nullopt;
}

std::string message_names() {
  std::string out;
  for (const mav::MessageInfo& info : mav::common_messages()) out += (out.empty() ? "" : ", ") + std::string(info.name);
  return out;
}

osprey::Time seconds(const osprey::Params& p, std::string_view name) {
  return osprey::from_seconds(p.get_double(name));
}

class Px4Driver final : public osprey::HardwareDriver, private px4::LinkEventSink {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "px4";
    d.version = "1.0.0";
    d.description = "PX4 autopilot over MAVLink 2: offboard attitude setpoints, mocap odometry, telemetry";
    d.default_rate_hz = 250.0;
    d.params = {
        ParamSpec::string("url").describe(
            "the link: udp://127.0.0.1:14540[?remote=HOST:PORT] (SITL, a UDP bridge) or serial:///dev/ttyACM0:921600"),
        ParamSpec::string("signing_key", "")
            .describe("MAVLink 2 signing key file (64 hex digits; relative to the graph file); empty: no signing"),
        ParamSpec::integer("system_id", 1).range(1, 255).describe("our MAVLink system id (the vehicle's)"),
        ParamSpec::integer("component_id", 191).range(1, 255).describe("our component id (191: onboard computer)"),
        ParamSpec::integer("target_system", 0).range(0, 255).describe("the autopilot's system id; 0: the first heard"),
        ParamSpec::integer("target_component", 1).range(1, 255).describe("the autopilot's component id"),
        ParamSpec::real("heartbeat_timeout", 1.5)
            .range(0.5, 60)
            .describe("link loss after this long without HEARTBEAT [s]"),
        ParamSpec::real("command_timeout", 0.5).range(0.05, 10).describe("wait for a COMMAND_ACK per attempt [s]"),
        ParamSpec::integer("command_retries", 3).range(0, 10).describe("resends of an unanswered command"),
        ParamSpec::real("timesync_period", 1.0).range(0.05, 60).describe("between TIMESYNC requests [s]"),
        ParamSpec::real("timesync_max_rtt", 0.2)
            .range(0.001, 5)
            .describe("longer TIMESYNC round trips are discarded [s]"),
        ParamSpec::map("rates").describe(
            "telemetry rates [Hz] to ask for, by MAVLink message name, over the defaults (HIGHRES_IMU 100, "
            "ATTITUDE_QUATERNION 100, LOCAL_POSITION_NED 50, SYS_STATUS 2, BATTERY_STATUS 1, EXTENDED_SYS_STATE 2); "
            "0 stops a message"),
        ParamSpec::string("engage", "command")
            .one_of({"command", "auto"})
            .describe("auto: OFFBOARD then ARM once setpoints have streamed > 1 s; command: on an engage command"),
        ParamSpec::boolean("body_rates", true).describe("send the setpoint's body rates as feed-forward"),
        ParamSpec::real("mocap_position_std", 0.005).range(1e-6, 10).describe("ODOMETRY position std. dev. [m]"),
        ParamSpec::real("mocap_angle_std", 0.01).range(1e-6, 3.2).describe("ODOMETRY attitude std. dev. [rad]"),
    };
    d.reports = {
        {"frames_sent", "MAVLink frames sent"},
        {"frames_received", "frames received from the autopilot's system"},
        {"bad_crc", "frames refused for a bad checksum"},
        {"frames_refused", "every frame the parser refused (CRC, truncated, unknown, signing)"},
        {"garbage_bytes", "bytes outside any frame"},
        {"writes_dropped", "frames the transport could not send"},
        {"setpoints_sent", "SET_ATTITUDE_TARGET frames"},
        {"setpoints_invalid", "setpoints not sent (not finite, zero quaternion)"},
        {"mocap_sent", "ODOMETRY frames"},
        {"commands_sent", "COMMAND_LONG frames, resends included"},
        {"commands_refused", "commands refused or timed out"},
        {"last_refusal", "the last refused command: name, MAV_RESULT and STATUSTEXT"},
        {"clock_offset_s", "TIMESYNC estimate: autopilot clock - osprey clock [s]"},
        {"clock_rtt_s", "round trip of the TIMESYNC sample the offset comes from [s]"},
        {"link_losses", "heartbeat timeouts"},
        {"engage_state", "the offboard engagement at the end"},
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    url_ = p.get_string("url");
    if (url_.rfind("udp://", 0) == 0) {
      (void)osprey::transport::parse_udp_url(url_);
    } else if (url_.rfind("serial://", 0) == 0) {
      (void)osprey::transport::parse_serial_url(url_);
    } else {
      throw InputError(p.where("url"), "url '" + url_ +
                                           "' is neither udp://HOST:PORT[?remote=HOST:PORT] nor "
                                           "serial:///dev/DEVICE:BAUD");
    }
    config_ = px4::LinkConfig{};
    if (const std::string& key = p.get_string("signing_key"); !key.empty()) {
      std::filesystem::path file = key;
      const auto& where = p.where("signing_key");
      if (file.is_relative() && where.known() && where.line > 0)
        file = std::filesystem::path(where.file).parent_path() / file;
      try {
        config_.signing_key = mav::load_signing_key(file);
      } catch (const InputError& e) {
        throw InputError(where, std::string("signing_key: ") + e.what());
      }
    }
    config_.system_id = static_cast<std::uint8_t>(p.get_int("system_id"));
    config_.component_id = static_cast<std::uint8_t>(p.get_int("component_id"));
    config_.target_system = static_cast<std::uint8_t>(p.get_int("target_system"));
    config_.target_component = static_cast<std::uint8_t>(p.get_int("target_component"));
    config_.heartbeat_timeout = seconds(p, "heartbeat_timeout");
    config_.command_timeout = seconds(p, "command_timeout");
    config_.command_retries = static_cast<int>(p.get_int("command_retries"));
    config_.timesync_period = seconds(p, "timesync_period");
    config_.timesync_max_rtt = seconds(p, "timesync_max_rtt");
    config_.send_body_rates = p.get_bool("body_rates");
    config_.mocap_position_std_m = p.get_double("mocap_position_std");
    config_.mocap_angle_std_rad = p.get_double("mocap_angle_std");
    for (const auto& [name, value] : p.at("rates").as_map()) {
      const auto id = message_id(name);
      if (!id)
        throw InputError(value.key_where(),
                         "rates: '" + name + "' is not a MAVLink message osprey knows (" + message_names() + ")");
      if (!value.is_number() || !std::isfinite(value.as_double()) || value.as_double() < 0 || value.as_double() > 1000)
        throw InputError(value.where(), "rates." + name + ": expected a rate in [0, 1000] Hz (0 stops the message)");
      bool replaced = false;
      for (auto& r : config_.message_rates)
        if (r.message_id == *id) r.rate_hz = value.as_double(), replaced = true;
      if (!replaced) config_.message_rates.push_back({*id, value.as_double()});
    }
    auto_engage_ = p.get_string("engage") == "auto";
  }

  void DoActivate() override {
    transport_ = osprey::transport::open_transport(url_);  // InputError naming the device and what to do
    px4::LinkEventSink* sink = this;
    link_ = std::make_unique<px4::Link>(*transport_, config_, sink);
    engage_requested_ = false;
    first_step_ = -1;
    heard_ = silence_reported_ = false;
  }

  void DoStep(osprey::Time t) override {
    link_->poll(t);
    if (first_step_ < 0) first_step_ = t;
    heard_ = heard_ || link_->connected();
    if (!heard_ && !silence_reported_ && t - first_step_ > config_.heartbeat_timeout) {
      // Never heard at all (a lost link is reported as such): say so once, and what to check.
      silence_reported_ = true;
      context().logger().error(
          "no HEARTBEAT from an autopilot on " + url_ + " within " +
          osprey::format_significant(osprey::to_seconds(config_.heartbeat_timeout)) +
          " s: is it powered and connected, and does the URL match its MAVLink link (udp: the remote port PX4 "
          "listens on, e.g. 14580 for SITL; serial: the device and baud rate)? No command is sent until it answers");
    }
    while (const auto c = command_.take()) {
      switch (c->command) {
        case VehicleCommand::kEngage: link_->request_engage(t); break;
        case VehicleCommand::kArm: link_->arm(t); break;
        case VehicleCommand::kDisarm: link_->disarm(t); break;
        case VehicleCommand::kLand: link_->land(t); break;
        case VehicleCommand::kHold: link_->hold(t); break;
        default: context().logger().warn("unknown autopilot command " + std::to_string(c->command) + " ignored");
      }
    }
    if (const auto sp = setpoint_.take()) {
      while (const auto newer = setpoint_.take()) (void)newer;  // only the newest is worth sending
      link_->send_setpoint(*sp, t);
    }
    if (const auto pose = mocap_.take()) {
      while (const auto newer = mocap_.take()) (void)newer;
      link_->send_mocap(*pose, t);
    }
    if (auto_engage_ && !engage_requested_) {
      link_->request_engage(t);
      engage_requested_ = true;
    }
    link_->update(t);

    auto m = imu_pool_.acquire();
    if (link_->take_imu(*m)) imu_.publish(std::shared_ptr<const osprey::msg::Imu>(std::move(m)));
    auto pose = pose_pool_.acquire();
    if (link_->take_pose(*pose)) attitude_.publish(std::shared_ptr<const osprey::msg::Pose>(std::move(pose)));
    auto b = battery_pool_.acquire();
    if (link_->take_battery(*b)) battery_.publish(std::shared_ptr<const osprey::msg::VehicleBattery>(std::move(b)));
    auto s = status_pool_.acquire();
    link_->status(*s, t);
    autopilot_.publish(std::shared_ptr<const VehicleStatus>(std::move(s)));
  }

  void DoDeactivate() override {
    if (!link_) return;
    const auto& st = link_->stats();
    const auto& ps = link_->parser().stats();
    auto& ctx = context();
    const auto count = [](std::uint64_t n) { return osprey::Value::from_int(static_cast<std::int64_t>(n)); };
    ctx.report("frames_sent", count(st.frames_sent));
    ctx.report("frames_received", count(st.frames_received));
    ctx.report("bad_crc", count(ps.bad_crc));
    ctx.report("frames_refused", count(ps.refused_frames()));
    ctx.report("garbage_bytes", count(ps.garbage_bytes));
    ctx.report("writes_dropped", count(transport_->stats().writes_dropped));
    ctx.report("setpoints_sent", count(st.setpoints_sent));
    ctx.report("setpoints_invalid", count(st.setpoints_invalid));
    ctx.report("mocap_sent", count(st.mocap_sent));
    ctx.report("commands_sent", count(st.commands_sent));
    ctx.report("commands_refused", count(st.commands_refused + st.commands_timed_out));
    ctx.report("last_refusal", osprey::Value::from_string(last_refusal_));
    ctx.report("clock_offset_s", osprey::Value::from_double(osprey::to_seconds(link_->clock_offset_ns())));
    ctx.report("clock_rtt_s", osprey::Value::from_double(osprey::to_seconds(link_->clock_offset_rtt_ns())));
    ctx.report("link_losses", count(st.link_losses));
    ctx.report("engage_state", osprey::Value::from_string(state_name(link_->engage_state())));
    link_.reset();
    transport_.reset();
  }

 private:
  void on_event(const px4::LinkEvent& e) override {
    auto& log = context().logger();
    using Kind = px4::LinkEvent::Kind;
    switch (e.kind) {
      case Kind::Connected: {
        const auto& id = link_->identity();
        log.info("autopilot " + std::to_string(id.system_id) + "/" + std::to_string(id.component_id) + " on " + url_ +
                 ": " + px4::mode_name(link_->autopilot_heartbeat().custom_mode) +
                 (link_->armed() ? ", armed" : ", disarmed"));
        break;
      }
      case Kind::LinkLost:
        log.error("link to the autopilot lost: no HEARTBEAT for " +
                  osprey::format_significant(osprey::to_seconds(config_.heartbeat_timeout)) + " s on " + url_);
        break;
      case Kind::CommandAccepted: break;
      case Kind::CommandRefused:
      case Kind::CommandTimedOut: {
        const px4::CommandOutcome& c = *e.command;
        last_refusal_ =
            command_name(c.command) + ": " +
            (e.kind == Kind::CommandTimedOut ? "no COMMAND_ACK after " + std::to_string(c.attempts) + " attempts"
                                             : px4::result_name(static_cast<std::uint8_t>(c.result))) +
            (c.text_view().empty() ? "" : " (" + std::string(c.text_view()) + ")");
        log.error("autopilot command " + last_refusal_);
        break;
      }
      case Kind::StateChanged: log.info(std::string("offboard: ") + state_name(e.engage_state)); break;
      case Kind::StatusText:
        if (e.severity <= static_cast<int>(px4::Severity::Warning))
          log.warn("autopilot: " + std::string(e.text));
        else
          log.debug("autopilot: " + std::string(e.text));
        break;
    }
  }

  osprey::InputPort<osprey::msg::VehicleAttitudeSetpoint> setpoint_{
      *this, "attitude_setpoint", "attitude, body rates, normalised thrust (osprey frames) -> SET_ATTITUDE_TARGET"};
  osprey::InputPort<osprey::msg::Pose> mocap_{*this, "mocap_pose",
                                              "base link pose from motion capture -> ODOMETRY (estimator MOCAP)"};
  osprey::InputPort<VehicleCommand> command_{*this, "command",
                                             "engage (OFFBOARD + ARM), arm, disarm, land, hold (AUTO.LOITER)"};
  osprey::OutputPort<osprey::msg::Imu> imu_{*this, "imu", "HIGHRES_IMU in base link axes (FLU), osprey's clock"};
  osprey::OutputPort<osprey::msg::Pose> attitude_{
      *this, "attitude", "PX4's estimate: ATTITUDE_QUATERNION with LOCAL_POSITION_NED, world ENU, osprey's clock"};
  osprey::OutputPort<osprey::msg::VehicleBattery> battery_{*this, "battery", "SYS_STATUS and BATTERY_STATUS"};
  osprey::OutputPort<VehicleStatus> autopilot_{
      *this, "autopilot", "link, mode, armed, offboard engagement, last command, clock offset; every step"};

  std::string url_;
  px4::LinkConfig config_;
  bool auto_engage_ = false;
  bool engage_requested_ = false;
  osprey::Time first_step_ = -1;
  bool heard_ = false, silence_reported_ = false;  // an autopilot's HEARTBEAT ever; the silence logged
  std::unique_ptr<osprey::transport::ByteTransport> transport_;
  std::unique_ptr<px4::Link> link_;
  std::string last_refusal_;
  osprey::MessagePool<osprey::msg::Imu> imu_pool_{osprey::msg::Imu{}};
  osprey::MessagePool<osprey::msg::Pose> pose_pool_{osprey::msg::Pose{}};
  osprey::MessagePool<osprey::msg::VehicleBattery> battery_pool_{osprey::msg::VehicleBattery{}};
  osprey::MessagePool<VehicleStatus> status_pool_{VehicleStatus{}};
};

}  // namespace

OSPREY_PLUGIN(Px4Driver)
