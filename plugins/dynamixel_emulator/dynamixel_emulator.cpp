// dynamixel_emulator: a chain of XM430 servos on a pseudo-terminal, in the simulator's process
// (plugins/dynamixel_emulator/README.md, issue 15). The dynamixel driver opens the pty's slave as
// it would a U2D2 (serial:///dev/pts/N:1000000); the servos' present positions come from the MuJoCo
// plant's joint_state (and gripper_state), their profiled goals go to its joint_command (and
// gripper_command): the same message types and port names as the driver's other side.
//
// The protocol is osprey's hand-written codec (osprey/dynamixel/), shared with the driver; the
// servos are servo_chain.hpp. Each step: the plant's newest state into the present registers, the
// profiles advanced, every instruction waiting on the pty answered, the setpoints published.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "osprey/dynamixel/protocol.hpp"
#include "osprey/dynamixel/servo_config.hpp"
#include "osprey/dynamixel/xm430.hpp"
#include "osprey/families/node_families.hpp"
#include "osprey/message_pool.hpp"
#include "osprey/messages/actuators.hpp"
#include "osprey/messages/gripper.hpp"
#include "osprey/messages/joint_state.hpp"
#include "osprey/multibody/model_param.hpp"
#include "osprey/plugin.hpp"
#include "osprey/transport/byte_transport.hpp"
#include "osprey/transport/pty.hpp"
#include "osprey/transport/serial.hpp"
#include "servo_chain.hpp"

namespace {

namespace dxl = osprey::dynamixel;
namespace xm = osprey::dynamixel::xm430;
namespace emu = osprey::dynamixel_emulator;
using osprey::InputError;
using osprey::Time;

/// Reads of the pty per step at most (the rest waits: step() stays bounded).
constexpr int kMaxReadsPerStep = 16;

class DynamixelEmulator final : public osprey::HardwareDriver {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "dynamixel_emulator";
    d.version = "1.0.0";
    d.description =
        "Dynamixel XM430 servo chain emulator on a pseudo-terminal (Protocol 2.0): present values from the plant's "
        "joint_state, profiled goals to its joint_command; faults by parameter";
    d.default_rate_hz = 1000.0;
    d.params = {
        ParamSpec::path("model").describe("model YAML (URDF + rotors): the joints, as the driver's"),
        ParamSpec::map("servos", true)
            .describe("the servos, the same map as the dynamixel driver's (ids, joints, ...)"),
        ParamSpec::string("url", std::string("pty"))
            .describe("pty: a pseudo-terminal whose slave the driver opens (its path in <out>/<node>.serial_device "
                      "and the serial_device report); or serial://DEVICE:BAUD (a null-modem cable)"),
        ParamSpec::string("device_link", std::string(""))
            .describe("url pty: also a symbolic link at this path to the pty's slave, a stable name for the driver's "
                      "url (serial://LINK:BAUD) given before the run (its folder: this user's, 0700); \"\": none"),
        ParamSpec::real("held_opening", 0.3)
            .range(0.06, 1.0)
            .describe("the gripper's opening (0 closed .. 1 open) where its jaws stop on a held object"),
        ParamSpec::integer("firmware", 46).range(0, 255).describe("the firmware version PING answers"),
        ParamSpec::real("torque_constant", 1.8)
            .range(0.01, 100)
            .describe("joint torque per ampere: the plant's torque as Present Current [N m/A]"),
        ParamSpec::reals("no_reply_ids", std::vector<double>{})
            .describe("fault: the servos with these ids do not answer (from no_reply_after on)"),
        ParamSpec::real("no_reply_after", 0.0).range(0, 1e6).describe("fault: ... from this time on [s]; 0: never"),
        ParamSpec::real("crc_error_rate", 0.0).range(0, 1).describe("fault: the fraction of replies with a bad CRC"),
        ParamSpec::integer("overload_id", 0).range(0, 252).describe("fault: this servo reports an overload (0: none)"),
        ParamSpec::real("overload_after", 0.0)
            .range(0, 1e6)
            .describe("fault: ... from this time on [s] (Hardware Error Status 0x20, alert bit, torque off)"),
        ParamSpec::integer("seed", 1).describe("of the CRC error draws"),
    };
    d.reports = {
        {"instructions", "instruction packets handled"},
        {"replies", "status packets sent"},
        {"crc_errors_injected", "replies sent with a corrupted CRC (fault)"},
        {"not_answered", "instructions to a servo with the no-reply fault"},
        {"packets_refused", "instruction packets the parser refused"},
        {"serial_device", "url pty: the pseudo-terminal the driver opens as its serial port"},
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    model_.emplace(osprey::multibody::model_from_param(p));
    servos_ = dxl::parse_servo_config(p.at("servos"), *model_, p.get_string("model"));
    url_ = p.get_string("url");
    device_link_ = p.get_string("device_link");
    held_opening_ = p.get_double("held_opening");
    if (!device_link_.empty() && url_ != "pty")
      throw InputError(p.where("device_link"), "parameter 'device_link': only with url pty (got url '" + url_ + "')");
    if (url_ != "pty") {
      try {
        (void)osprey::transport::parse_serial_url(url_);  // the port opens at activation
      } catch (const InputError& e) {
        throw InputError(p.where("url"), std::string("parameter 'url': '") + url_ + "': " + e.what());
      }
    }
    torque_constant_ = p.get_double("torque_constant");
    std::vector<emu::ServoChain::Servo> chain;
    const auto no_reply = p.get_doubles("no_reply_ids");
    const auto overload_id = p.get_int("overload_id");
    bool overload_found = overload_id == 0;
    for (const dxl::ServoConfig& s : servos_) {
      emu::ServoChain::Servo e;
      e.id = s.id;
      e.model_number = s.model_number;
      e.firmware = static_cast<std::uint8_t>(p.get_int("firmware"));
      if (std::find(no_reply.begin(), no_reply.end(), double(s.id)) != no_reply.end()) {
        const double after = p.get_double("no_reply_after");
        if (after > 0)
          e.faults.no_reply_after_s = after;
        else
          e.faults.no_reply = true;
      }
      if (s.id == overload_id) {
        e.faults.overload_after_s = p.get_double("overload_after");
        overload_found = true;
      }
      chain.push_back(e);
    }
    if (!overload_found)
      throw InputError(p.where("overload_id"),
                       "parameter 'overload_id': no servo has id " + std::to_string(overload_id));
    chain_.emplace(std::move(chain), p.get_double("crc_error_rate"), static_cast<std::uint64_t>(p.get_int("seed")));
    n_ = model_->num_joints();
    command_.position = Eigen::VectorXd::Zero(n_);
    command_.torque = Eigen::VectorXd::Zero(n_);
    for (const auto& s : servos_)
      if (!s.gripper()) command_.position[s.joint_index] = std::clamp(0.0, s.lower, s.upper);
    out_.reserve(4096);
    dt_ = 1.0 / context().rate_hz();
  }

  void DoActivate() override {
    if (url_ == "pty") {
      auto pty = std::make_unique<osprey::transport::PtyTransport>();
      serial_device_ = pty->slave_path();
      if (!device_link_.empty()) pty->link_slave(device_link_);
      osprey::transport::announce_slave(*pty, context(), "Dynamixel servo emulator");
      transport_ = std::move(pty);
      context().report("serial_device", osprey::Value::from_string(serial_device_));
    } else {
      transport_ = osprey::transport::open_transport(url_);
    }
    log().info("Dynamixel servo emulator (" + std::to_string(servos_.size()) + " XM430) on " + transport_->url());
  }

  void DoStep(Time t) override {
    read_plant();
    chain_->update(t, dt_);
    for (int k = 0; k < kMaxReadsPerStep; ++k) {
      const std::size_t n = transport_->read(rx_);
      if (n == 0) break;
      std::span<const std::uint8_t> input(rx_.data(), n);
      while (const dxl::Packet* packet = parser_.next(input)) {
        chain_->handle(*packet, t, out_);
        if (!out_.empty()) transport_->write(out_);
      }
    }
    publish(t);
  }

  void DoDeactivate() override {
    if (!chain_) return;
    const auto& k = chain_->counters();
    auto& c = context();
    const auto count = [](std::uint64_t v) { return osprey::Value::from_int(static_cast<std::int64_t>(v)); };
    c.report("instructions", count(k.instructions));
    c.report("replies", count(k.replies));
    c.report("crc_errors_injected", count(k.crc_errors_injected));
    c.report("not_answered", count(k.not_answered));
    c.report("packets_refused", count(parser_.stats().refused()));
    if (!serial_device_.empty()) c.report("serial_device", osprey::Value::from_string(serial_device_));
    transport_.reset();
  }

 private:
  void read_plant() {
    const auto js = joint_state_.latest();
    const auto gs = gripper_state_.latest();
    for (std::size_t i = 0; i < servos_.size(); ++i) {
      const dxl::ServoConfig& s = servos_[i];
      double q = 0, qd = 0, tau = 0;
      if (s.gripper()) {
        if (!gs) continue;
        // Squeezing an object: the jaws stop on it, short of closed (the plant's gripper closes its
        // stroke and welds the object instead), and the grip current flows (the plant has no
        // gripper torque): what a current-based position servo shows of a held object.
        const double opening = gs->held ? std::max(gs->opening, held_opening_) : gs->opening;
        q = s.closed + opening * (s.open - s.closed);
        if (gs->held) tau = s.direction * s.grip_current * torque_constant_;
      } else {
        if (!js || js->position.size() != n_) continue;
        q = js->position[s.joint_index];
        qd = js->velocity.size() == n_ ? js->velocity[s.joint_index] : 0.0;
        tau = js->torque.size() == n_ ? js->torque[s.joint_index] : 0.0;
      }
      const std::int32_t ticks = xm::ticks_from_radians(s.servo_angle(q));
      const auto velocity = static_cast<std::int32_t>(std::lround(s.direction * qd / xm::kRadPerSecondPerUnit));
      const std::int16_t current = xm::units_from_amperes(s.direction * tau / torque_constant_);
      chain_->set_present(i, ticks, velocity, current);
    }
  }

  void publish(Time t) {
    bool any = false, gripper = false;
    bool close = false;
    bool current_mode = false;
    for (std::size_t i = 0; i < servos_.size(); ++i) {
      const dxl::ServoConfig& s = servos_[i];
      if (!chain_->torque_on(i)) continue;  // limp: the plant keeps its last command
      const double q = s.joint_angle(xm::radians_from_ticks(chain_->setpoint(i)));
      if (s.gripper()) {
        gripper = true;
        close = std::abs(q - s.closed) < std::abs(q - s.open);
      } else if (chain_->operating_mode(i) == xm::kModeCurrent) {
        // Current mode: Goal Current is the joint's torque (the plant in torque mode).
        command_.torque[s.joint_index] =
            s.direction * xm::amperes_from_units(chain_->goal_current(i)) * torque_constant_;
        current_mode = any = true;
      } else {
        command_.position[s.joint_index] = q;
        command_.torque[s.joint_index] = 0.0;
        any = true;
      }
    }
    if (any) {
      command_.stamp = t;
      // One mode for the whole arm (a JointCommand has one): current when any servo is in current mode.
      command_.mode = current_mode ? osprey::msg::JointControlMode::kTorque : osprey::msg::JointControlMode::kPosition;
      joint_command_.publish(command_);
    }
    if (gripper && (!gripper_sent_ || close != gripper_close_)) {
      osprey::msg::GripperCommand g;
      g.stamp = t;
      g.close = close;
      gripper_command_.publish(g);
      gripper_sent_ = true;
      gripper_close_ = close;
    }
  }

  osprey::InputPort<osprey::msg::JointState> joint_state_{
      *this, "joint_state", "the plant's joints (model order): Present Position, Velocity, Current"};
  osprey::InputPort<osprey::msg::GripperState> gripper_state_{*this, "gripper_state",
                                                              "the plant's gripper: the gripper servo's position"};
  osprey::OutputPort<osprey::msg::JointCommand> joint_command_{
      *this, "joint_command",
      "the servos' profiled goals (position mode; torque mode: Goal Current x torque_constant), while their torque is "
      "on"};
  osprey::OutputPort<osprey::msg::GripperCommand> gripper_command_{
      *this, "gripper_command", "close when the gripper servo's goal is nearer closed than open (on a change)"};

  std::optional<osprey::multibody::Model> model_;
  std::vector<dxl::ServoConfig> servos_;
  std::optional<emu::ServoChain> chain_;
  std::string url_;
  std::string device_link_;
  double held_opening_ = 0.3;
  std::string serial_device_;
  double torque_constant_ = 1.8;
  double dt_ = 0.001;
  Eigen::Index n_ = 0;
  std::unique_ptr<osprey::transport::ByteTransport> transport_;
  dxl::Parser parser_{dxl::Accept::Instructions};
  std::array<std::uint8_t, 1024> rx_{};
  std::vector<std::uint8_t> out_;
  osprey::msg::JointCommand command_;
  bool gripper_sent_ = false;
  bool gripper_close_ = false;
};

}  // namespace

OSPREY_PLUGIN(DynamixelEmulator)
