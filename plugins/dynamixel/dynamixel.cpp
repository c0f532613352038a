// dynamixel: the hardware driver of an arm's Dynamixel servos (XM430) on a Protocol 2.0 bus
// (plugins/dynamixel/README.md, issue 15).
//
// Glue only: the protocol is osprey's hand-written codec (osprey/dynamixel/: Debian and npm package
// no Dynamixel library), the bytes go through osprey::transport's serial port, and the servos'
// mapping to the URDF's joints is osprey/dynamixel/servo_config.hpp (shared with the emulator).
// The ports are the MuJoCo plant's (joint_state, gripper_state out; joint_command, gripper_command
// in), so a graph swaps the plant for this driver without touching the estimator or joint_pid.
//
// No I/O thread and no wait: each step polls the bus, and starts the next transaction when the
// last is over. Setup (after activation): PING every servo and check its model number, torque off,
// operating mode (position; current-based position for the gripper), the gripper's goal current,
// torque on. Then each step: the replies of the last SYNC_READ (present current, velocity and
// position of every servo, one transaction) are published, the newest goals go out in one
// SYNC_WRITE (Goal Position; with joint_mode current, Goal Current from torque commands), and the
// next SYNC_READ starts; every error_check_period (and after a status with
// the alert bit) a SYNC_READ of Hardware Error Status instead. A servo with a hardware error, or
// without a reply max_missed times in a row, is reported failed on `servo_status` and logged once.
// Buffers are sized at configuration and messages come from pools: nothing allocates per step.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "osprey/dynamixel/bus.hpp"
#include "osprey/dynamixel/protocol.hpp"
#include "osprey/dynamixel/servo_config.hpp"
#include "osprey/dynamixel/xm430.hpp"
#include "osprey/families/node_families.hpp"
#include "osprey/format.hpp"
#include "osprey/message_pool.hpp"
#include "osprey/messages/actuators.hpp"
#include "osprey/messages/gripper.hpp"
#include "osprey/messages/joint_state.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/multibody/model_param.hpp"
#include "osprey/plugin.hpp"
#include "osprey/transport/byte_transport.hpp"
#include "osprey/transport/serial.hpp"

namespace {

namespace dxl = osprey::dynamixel;
namespace xm = osprey::dynamixel::xm430;
using osprey::InputError;
using osprey::Time;

/// servo_status values besides a Hardware Error Status byte (> 0).
constexpr double kStatusOk = 0.0;
constexpr double kStatusNoReply = -1.0;
constexpr double kStatusSetupFailed = -2.0;

struct SetupAction {
  enum Kind { Ping, Write } kind = Ping;
  std::size_t servo = 0;
  std::uint16_t address = 0;
  std::uint8_t size = 1;
  std::int32_t value = 0;
  const char* what = "";
};

class DynamixelDriver final : public osprey::HardwareDriver {
 public:
  static osprey::PluginDescriptor describe() {
    using osprey::ParamSpec;
    osprey::PluginDescriptor d;
    d.name = "dynamixel";
    d.version = "1.0.0";
    d.description =
        "Dynamixel XM430 servos on a Protocol 2.0 bus: the arm's joints and the gripper, with the MuJoCo plant's "
        "ports (joint_state, gripper_state, joint_command, gripper_command)";
    d.default_rate_hz = 250.0;
    d.params = {
        ParamSpec::string("url").describe(
            "the bus: serial://DEVICE:BAUD, e.g. serial:///dev/ttyUSB0:1000000 (a U2D2; baud up to 4000000)"),
        ParamSpec::path("model").describe("model YAML (URDF + rotors): the joints the servos drive, and their limits"),
        ParamSpec::map("servos", true)
            .describe("name -> {id, model: xm430-w350, joint: URDF joint or gripper, zero_offset [rad], direction "
                      "(1/-1), limits [rad] (within the URDF's), open, closed [rad] and grip_current [A] (gripper)}"),
        ParamSpec::real("reply_timeout", 0.008)
            .range(0.0005, 2)
            .describe("a transaction's replies missing this long are a timeout (counted; the next step retries) [s]"),
        ParamSpec::integer("setup_retries", 3).range(0, 100).describe("resends of an unanswered setup instruction"),
        ParamSpec::integer("max_missed", 25)
            .range(1, 100000)
            .describe("reads in a row without a servo's reply before its joint is reported failed"),
        ParamSpec::real("error_check_period", 0.5)
            .range(0.01, 3600)
            .describe("between reads of every servo's Hardware Error Status (also after an alert) [s]"),
        ParamSpec::real("torque_constant", 1.8)
            .range(0.01, 100)
            .describe("joint torque per ampere of Present Current (XM430-W350 at 12 V: about 1.8) [N m/A]"),
        ParamSpec::string("joint_mode", std::string("position"))
            .one_of({"position", "current"})
            .describe("the arm's servos: position (Goal Position from position commands) or current (Goal Current "
                      "= torque / torque_constant from torque commands, the paper's u; zero beyond a joint limit)"),
    };
    d.reports = {
        {"servos_ready", "servos set up and in the cyclic read"},
        {"cycles", "SYNC_READs of present current, velocity and position completed"},
        {"read_timeouts", "reads with replies missing at their timeout (each retried at the next step)"},
        {"replies_missing", "servo replies missing at a timeout"},
        {"bad_crc", "status packets refused for a bad CRC"},
        {"packets_refused", "every packet the parser refused (CRC, truncated, oversized, ...)"},
        {"garbage_bytes", "bytes outside any packet"},
        {"error_statuses", "replies with an error code"},
        {"alerts", "replies with the hardware alert bit"},
        {"writes_dropped", "packets the transport did not take"},
        {"failed_servos", "servos reported failed, with why"},
    };
    return d;
  }

 protected:
  void DoConfigure(const osprey::Params& p) override {
    url_ = p.get_string("url");
    try {
      (void)osprey::transport::parse_serial_url(url_);
    } catch (const InputError& e) {
      throw InputError(p.where("url"), std::string("parameter 'url': ") + e.what());
    }
    model_.emplace(osprey::multibody::model_from_param(p));
    servos_ = dxl::parse_servo_config(p.at("servos"), *model_, p.get_string("model"));
    if (servos_.size() > dxl::kMaxReplies)
      throw InputError(p.where("servos"), "servos: at most " + std::to_string(dxl::kMaxReplies) + " on one bus");
    reply_timeout_ = osprey::from_seconds(p.get_double("reply_timeout"));
    setup_retries_ = static_cast<int>(p.get_int("setup_retries"));
    max_missed_ = static_cast<int>(p.get_int("max_missed"));
    error_check_period_ = osprey::from_seconds(p.get_double("error_check_period"));
    torque_constant_ = p.get_double("torque_constant");
    current_mode_ = p.get_string("joint_mode") == "current";
    n_ = model_->num_joints();

    setup_.clear();
    for (std::size_t i = 0; i < servos_.size(); ++i) {
      const dxl::ServoConfig& s = servos_[i];
      setup_.push_back({SetupAction::Ping, i, 0, 0, 0, "PING"});
      setup_.push_back({SetupAction::Write, i, xm::kTorqueEnable, 1, 0, "torque off"});
      setup_.push_back({SetupAction::Write, i, xm::kOperatingMode, 1,
                        s.gripper()     ? xm::kModeCurrentBasedPosition
                        : current_mode_ ? xm::kModeCurrent
                                        : xm::kModePosition,
                        "operating mode"});
      if (s.gripper())
        setup_.push_back({SetupAction::Write, i, xm::kGoalCurrent, 2, xm::units_from_amperes(s.grip_current),
                          "goal current (the grip)"});
      setup_.push_back({SetupAction::Write, i, xm::kTorqueEnable, 1, 1, "torque on"});
    }
    state_.assign(servos_.size(), ServoState{});
    gripper_ = -1;
    for (std::size_t i = 0; i < servos_.size(); ++i)
      if (servos_[i].gripper()) gripper_ = static_cast<int>(i);

    osprey::msg::JointState js;
    js.position = js.velocity = js.torque = Eigen::VectorXd::Zero(n_);
    joint_pool_.emplace(js);
    osprey::msg::Vector status;
    status.data.assign(servos_.size(), kStatusOk);
    status_pool_.emplace(status);
    failed_text_.clear();
  }

  void DoActivate() override {
    transport_ = osprey::transport::open_transport(url_);  // InputError naming the device and what to do
    bus_ = std::make_unique<dxl::Bus>(*transport_, reply_timeout_);
    next_setup_ = 0;
    attempts_ = 0;
    running_ = false;
    pending_ = Pending::None;
    for (auto& s : state_) s = ServoState{};
    log().info("dynamixel bus " + url_ + ": setting up " + std::to_string(servos_.size()) + " servos");
  }

  void DoStep(Time t) override {
    if (bus_->state() == dxl::Bus::State::Waiting) bus_->poll(t);
    if (bus_->state() == dxl::Bus::State::Waiting) return;  // replies still due: nothing else fits on the bus
    if (!running_) {
      setup_step(t);
      return;
    }
    switch (pending_) {
      case Pending::Read: finish_read(t); break;
      case Pending::ErrorRead: finish_error_read(t); break;
      case Pending::None: break;
    }
    pending_ = Pending::None;
    take_commands();
    write_goals(t);
    if (active_count_ == 0) {
      publish_status(t);  // nothing to read: the failures are all there is to say
      return;
    }
    if (t >= next_error_check_ || alert_seen_) {
      const std::size_t n = dxl::encode_sync_read(out_, xm::kHardwareErrorStatus, 1, active_ids());
      bus_->begin(std::span<const std::uint8_t>(out_.data(), n), active_ids(), t);
      pending_ = Pending::ErrorRead;
      next_error_check_ = t + error_check_period_;
      alert_seen_ = false;
    } else {
      const std::size_t n = dxl::encode_sync_read(out_, xm::kPresentBlock, xm::kPresentBlockLength, active_ids());
      bus_->begin(std::span<const std::uint8_t>(out_.data(), n), active_ids(), t);
      pending_ = Pending::Read;
    }
  }

  void DoDeactivate() override {
    if (!bus_) return;
    // Torque off on the way out is not done: an arm that goes limp may fall on the vehicle; the
    // servos hold their last goal, as they would on a lost link.
    const auto& bs = bus_->stats();
    const auto& ps = bus_->parser().stats();
    auto& c = context();
    const auto count = [](std::uint64_t v) { return osprey::Value::from_int(static_cast<std::int64_t>(v)); };
    c.report("servos_ready", count(active_count_));
    c.report("cycles", count(cycles_));
    c.report("read_timeouts", count(bs.timeouts));
    c.report("replies_missing", count(bs.missing));
    c.report("bad_crc", count(ps.bad_crc));
    c.report("packets_refused", count(ps.refused()));
    c.report("garbage_bytes", count(ps.garbage_bytes));
    c.report("error_statuses", count(bs.error_status));
    c.report("alerts", count(bs.alerts));
    c.report("writes_dropped", count(bs.send_failures));
    c.report("failed_servos", osprey::Value::from_string(failed_text_.empty() ? "none" : failed_text_));
    bus_.reset();
    transport_.reset();
  }

 private:
  enum class Pending { None, Read, ErrorRead };

  struct ServoState {
    bool ready = false;  ///< set up, in the cyclic read
    double status =
        kStatusOk;   ///< servo_status: 0, a Hardware Error Status byte, or kStatusNoReply / kStatusSetupFailed
    int missed = 0;  ///< reads in a row without its reply
    bool have_present = false;
    double position = 0, velocity = 0, current = 0;  ///< joint space [rad], [rad/s]; [A]
    std::int32_t goal_ticks = -1;                    ///< -1: none yet (hold where it is)
    bool have_current = false;                       ///< joint_mode current: a goal current was commanded
    double torque = 0.0;                             ///< joint_mode current: the commanded joint torque [N m]
  };

  std::string servo_text(std::size_t i) const {
    return "servo '" + servos_[i].name + "' (id " + std::to_string(servos_[i].id) + ")";
  }
  std::string joint_text(std::size_t i) const {
    return servos_[i].gripper() ? "the gripper" : "joint '" + servos_[i].joint + "'";
  }

  void fail_servo(std::size_t i, double status, const std::string& why) {
    ServoState& s = state_[i];
    if (s.status > 0 && status < 0) return;  // a hardware error stays (until a power cycle), silent or not
    const bool first = s.status == kStatusOk || (status > 0 && s.status < 0);  // a hardware error is news
    s.status = status;
    if (!first) return;
    const std::string text = servo_text(i) + " on " + url_ + ": " + why + "; " + joint_text(i) + " reported failed";
    log().error(text);
    failed_text_ +=
        (failed_text_.empty() ? "" : "; ") + servos_[i].name + " (id " + std::to_string(servos_[i].id) + "): " + why;
  }

  std::span<const std::uint8_t> active_ids() const { return {active_ids_.data(), active_count_}; }

  // ---- setup

  void setup_step(Time t) {
    if (next_setup_ < setup_.size() && bus_->state() != dxl::Bus::State::Idle && attempts_ > 0) {
      const SetupAction& a = setup_[next_setup_];
      const dxl::ServoConfig& s = servos_[a.servo];
      if (bus_->state() == dxl::Bus::State::Done) {
        const dxl::Reply& r = bus_->reply(0);
        if (r.error & dxl::kErrorMask) {
          fail_servo(a.servo, kStatusSetupFailed,
                     std::string("setup: ") + a.what + " refused with a " + dxl::describe_error(r.error));
        } else if (a.kind == SetupAction::Ping && (r.size < 3 || dxl::get_u16(r.data(), 0) != s.model_number)) {
          const std::string is = r.size >= 3 ? xm::model_name(dxl::get_u16(r.data(), 0)) : "a short reply";
          fail_servo(a.servo, kStatusSetupFailed,
                     "answers PING as " + is + ", the config says " + s.model + ": another servo has this id");
        }
        if (r.error & dxl::kErrorAlert) alert_seen_ = true;
        advance();
      } else if (attempts_ > setup_retries_) {
        fail_servo(
            a.servo, kStatusNoReply,
            std::string("no answer to ") + a.what + " within " +
                osprey::format_significant(osprey::to_seconds(reply_timeout_)) + " s (" + std::to_string(attempts_) +
                " attempts): is it powered, on this bus at this baud rate, with id " + std::to_string(s.id) + "?");
        advance();
      }
    }
    while (next_setup_ < setup_.size() && state_[setup_[next_setup_].servo].status != kStatusOk) advance();
    if (next_setup_ >= setup_.size()) {
      start_running(t);
      return;
    }
    const SetupAction& a = setup_[next_setup_];
    const std::uint8_t id = servos_[a.servo].id;
    std::size_t n = 0;
    if (a.kind == SetupAction::Ping) {
      n = dxl::encode_ping(out_, id);
    } else {
      std::uint8_t data[4];
      dxl::put_u32(data, static_cast<std::uint32_t>(a.value));
      n = dxl::encode_write(out_, id, a.address, std::span<const std::uint8_t>(data, a.size));
    }
    const std::uint8_t expect[1] = {id};
    bus_->begin(std::span<const std::uint8_t>(out_.data(), n), expect, t);
    ++attempts_;
  }

  void advance() {
    ++next_setup_;
    attempts_ = 0;
  }

  void start_running(Time t) {
    running_ = true;
    active_count_ = 0;
    for (std::size_t i = 0; i < servos_.size(); ++i) {
      if (state_[i].status != kStatusOk) continue;
      state_[i].ready = true;
      active_index_[active_count_] = i;
      active_ids_[active_count_++] = servos_[i].id;
    }
    next_error_check_ = t;
    publish_status(t);
    if (active_count_ == servos_.size())
      log().info("dynamixel bus " + url_ + ": " + std::to_string(active_count_) + " servos ready");
    else
      log().error("dynamixel bus " + url_ + ": " + std::to_string(active_count_) + " of " +
                  std::to_string(servos_.size()) + " servos ready (" + failed_text_ + ")");
  }

  // ---- the cycle

  void finish_read(Time t) {
    bool any = false;
    for (std::size_t k = 0; k < active_count_; ++k) {
      const std::size_t i = active_index_[k];
      const dxl::Reply& r = bus_->reply(k);
      ServoState& s = state_[i];
      if (!r.received) {
        if (++s.missed == max_missed_)
          fail_servo(i, kStatusNoReply, "no reply to " + std::to_string(max_missed_) + " reads in a row");
        continue;
      }
      if (s.missed >= max_missed_ && s.status == kStatusNoReply) {
        s.status = kStatusOk;  // it answers again (a loose connector)
        log().warn(servo_text(i) + " answers again after " + std::to_string(s.missed) + " missed reads");
      }
      s.missed = 0;
      if ((r.error & dxl::kErrorAlert) && s.status <= 0) alert_seen_ = true;  // not yet known: read why
      if ((r.error & dxl::kErrorMask) || r.size < xm::kPresentBlockLength) continue;
      const auto data = r.data();
      const dxl::ServoConfig& c = servos_[i];
      const auto current = static_cast<std::int16_t>(dxl::get_u16(data, 0));
      const auto velocity = static_cast<std::int32_t>(dxl::get_u32(data, 2));
      const auto ticks = static_cast<std::int32_t>(dxl::get_u32(data, 6));
      s.position = c.joint_angle(xm::radians_from_ticks(ticks));
      s.velocity = c.direction * xm::rad_per_s_from_units(velocity);
      s.current = xm::amperes_from_units(current);
      if (!s.have_present && s.goal_ticks < 0) s.goal_ticks = ticks;  // hold where it is until a command
      s.have_present = true;
      any = true;
    }
    if (any) {
      ++cycles_;
      publish(t);
    }
    publish_status(t);
  }

  void finish_error_read(Time t) {
    for (std::size_t k = 0; k < active_count_; ++k) {
      const dxl::Reply& r = bus_->reply(k);
      if (!r.received || r.size < 1 || (r.error & dxl::kErrorMask)) continue;
      const std::uint8_t bits = r.params[0];
      if (bits != 0) {
        const std::size_t i = active_index_[k];
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02X", bits);
        fail_servo(i, bits,
                   "hardware error: " + xm::hardware_error_text(bits) + " (Hardware Error Status " + hex +
                       "; the servo turned its torque off; power-cycle or REBOOT it)");
      }
    }
    publish_status(t);
  }

  void take_commands() {
    if (auto c = joint_command_.take()) {
      while (auto newer = joint_command_.take()) c = std::move(newer);
      const auto wanted =
          current_mode_ ? osprey::msg::JointControlMode::kTorque : osprey::msg::JointControlMode::kPosition;
      const Eigen::VectorXd& values = current_mode_ ? c->torque : c->position;
      if (c->mode != wanted || values.size() != n_ || !values.allFinite()) {
        if (!warned_command_)
          log().warn(std::string("joint_command ignored: the servos take ") + (current_mode_ ? "torque" : "position") +
                     " commands of " + std::to_string(n_) + " finite values (joint_mode " +
                     (current_mode_ ? "current" : "position") + ")");
        warned_command_ = true;
      } else if (current_mode_) {
        for (std::size_t i = 0; i < servos_.size(); ++i) {
          if (servos_[i].gripper()) continue;
          state_[i].torque = values[servos_[i].joint_index];
          state_[i].have_current = true;
        }
        goals_changed_ = true;
      } else {
        for (std::size_t i = 0; i < servos_.size(); ++i) {
          const dxl::ServoConfig& s = servos_[i];
          if (s.gripper()) continue;
          const double q = std::clamp(c->position[s.joint_index], s.lower, s.upper);
          state_[i].goal_ticks = std::clamp(xm::ticks_from_radians(s.servo_angle(q)), 0, xm::kMaxTick);
        }
        goals_changed_ = true;
      }
    }
    if (auto g = gripper_command_.take()) {
      while (auto newer = gripper_command_.take()) g = std::move(newer);
      if (gripper_ >= 0) {
        const dxl::ServoConfig& s = servos_[static_cast<std::size_t>(gripper_)];
        gripper_close_ = g->close;
        state_[static_cast<std::size_t>(gripper_)].goal_ticks =
            std::clamp(xm::ticks_from_radians(s.servo_angle(g->close ? s.closed : s.open)), 0, xm::kMaxTick);
        goals_changed_ = true;
      }
    }
  }

  void write_goals(Time t) {
    if (current_mode_) write_currents(t);
    if (!goals_changed_) return;
    std::size_t count = 0;
    for (std::size_t k = 0; k < active_count_; ++k) {
      const std::size_t i = active_index_[k];
      if (current_mode_ && !servos_[i].gripper()) continue;            // Goal Current, above
      if (state_[i].goal_ticks < 0 || state_[i].status > 0) continue;  // no goal yet, or a hardware error
      write_ids_[count] = servos_[i].id;
      dxl::put_u32(write_data_.data() + 4 * count, static_cast<std::uint32_t>(state_[i].goal_ticks));
      ++count;
    }
    goals_changed_ = false;
    if (count == 0) return;
    const std::size_t n = dxl::encode_sync_write(out_, xm::kGoalPosition, 4, std::span(write_ids_.data(), count),
                                                 std::span<const std::uint8_t>(write_data_.data(), 4 * count));
    bus_->begin(std::span<const std::uint8_t>(out_.data(), n), {}, t);
  }

  /// joint_mode current: SYNC_WRITE of Goal Current, every step (the limit guard depends on the
  /// newest positions). A servo outside its joint's limits gets no current pushing it further out.
  void write_currents(Time t) {
    std::size_t count = 0;
    for (std::size_t k = 0; k < active_count_; ++k) {
      const std::size_t i = active_index_[k];
      const dxl::ServoConfig& c = servos_[i];
      const ServoState& s = state_[i];
      if (c.gripper() || !s.have_current || s.status > 0) continue;
      double tau = s.torque;
      if ((s.position >= c.upper && tau > 0) || (s.position <= c.lower && tau < 0)) tau = 0;
      write_ids_[count] = c.id;
      dxl::put_u16(write_data_.data() + 2 * count,
                   static_cast<std::uint16_t>(xm::units_from_amperes(c.direction * tau / torque_constant_)));
      ++count;
    }
    if (count == 0) return;
    const std::size_t n = dxl::encode_sync_write(out_, xm::kGoalCurrent, 2, std::span(write_ids_.data(), count),
                                                 std::span<const std::uint8_t>(write_data_.data(), 2 * count));
    bus_->begin(std::span<const std::uint8_t>(out_.data(), n), {}, t);
  }

  void publish(Time t) {
    if (n_ > 0) {
      auto m = joint_pool_->acquire();
      m->stamp = t;
      for (std::size_t i = 0; i < servos_.size(); ++i) {
        const dxl::ServoConfig& c = servos_[i];
        if (c.gripper()) continue;
        m->position[c.joint_index] = state_[i].position;
        m->velocity[c.joint_index] = state_[i].velocity;
        m->torque[c.joint_index] = c.direction * state_[i].current * torque_constant_;
      }
      joint_state_.publish(std::shared_ptr<const osprey::msg::JointState>(std::move(m)));
    }
    if (gripper_ >= 0) {
      const auto i = static_cast<std::size_t>(gripper_);
      const dxl::ServoConfig& c = servos_[i];
      auto gm = gripper_pool_.acquire();
      osprey::msg::GripperState& g = *gm;
      g.stamp = t;
      g.opening = std::clamp((state_[i].position - c.closed) / (c.open - c.closed), 0.0, 1.0);
      g.closed = g.opening < 0.05;
      // Current-based position: squeezing an object stops the jaws short of closed at the grip
      // current. That, with a close command, is the only sign of an object a servo gives.
      g.held = gripper_close_ && state_[i].status == kStatusOk && !g.closed &&
               std::abs(state_[i].current) >= 0.8 * c.grip_current;
      gripper_state_.publish(std::shared_ptr<const osprey::msg::GripperState>(std::move(gm)));
    }
  }

  void publish_status(Time t) {
    auto m = status_pool_->acquire();
    m->stamp = t;
    for (std::size_t i = 0; i < servos_.size(); ++i) m->data[i] = state_[i].status;
    servo_status_.publish(std::shared_ptr<const osprey::msg::Vector>(std::move(m)));
  }

  osprey::InputPort<osprey::msg::JointCommand> joint_command_{
      *this, "joint_command", "position references of every joint (model order) -> SYNC_WRITE Goal Position"};
  osprey::InputPort<osprey::msg::GripperCommand> gripper_command_{
      *this, "gripper_command", "close / open -> the gripper servo's closed / open goal"};
  osprey::OutputPort<osprey::msg::JointState> joint_state_{
      *this, "joint_state", "present positions, velocities and torques (current x torque_constant), model order"};
  osprey::OutputPort<osprey::msg::GripperState> gripper_state_{
      *this, "gripper_state", "opening from the gripper servo's position; held: closing and at the grip current"};
  osprey::OutputPort<osprey::msg::Vector> servo_status_{
      *this, "servo_status",
      "one value per servo in id order: 0 ok, > 0 its Hardware Error Status (failed), -1 no reply, -2 setup failed"};

  std::string url_;
  std::optional<osprey::multibody::Model> model_;
  std::vector<dxl::ServoConfig> servos_;
  std::vector<ServoState> state_;
  std::vector<SetupAction> setup_;
  Time reply_timeout_ = 0;
  int setup_retries_ = 3;
  int max_missed_ = 25;
  Time error_check_period_ = 0;
  double torque_constant_ = 1.8;
  bool current_mode_ = false;
  Eigen::Index n_ = 0;
  int gripper_ = -1;

  std::unique_ptr<osprey::transport::ByteTransport> transport_;
  std::unique_ptr<dxl::Bus> bus_;
  std::size_t next_setup_ = 0;
  int attempts_ = 0;
  bool running_ = false;
  Pending pending_ = Pending::None;
  std::array<std::uint8_t, dxl::kMaxReplies> active_ids_{};
  std::array<std::size_t, dxl::kMaxReplies> active_index_{};
  std::size_t active_count_ = 0;
  std::array<std::uint8_t, dxl::kMaxReplies> write_ids_{};
  std::array<std::uint8_t, 4 * dxl::kMaxReplies> write_data_{};
  std::array<std::uint8_t, dxl::kMaxPacketSize> out_{};
  bool goals_changed_ = false;
  bool gripper_close_ = false;
  bool alert_seen_ = false;
  bool warned_command_ = false;
  Time next_error_check_ = 0;
  std::uint64_t cycles_ = 0;
  std::string failed_text_;
  std::optional<osprey::MessagePool<osprey::msg::JointState>> joint_pool_;
  std::optional<osprey::MessagePool<osprey::msg::Vector>> status_pool_;
  osprey::MessagePool<osprey::msg::GripperState> gripper_pool_{osprey::msg::GripperState{}};
};

}  // namespace

OSPREY_PLUGIN(DynamixelDriver)
