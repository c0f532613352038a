// The px4 driver (plugins/px4/) against the PX4 emulator (plugins/px4_emulator/) with the MuJoCo
// plant behind it (configs/graphs/sitl_vehicle.yaml), in real time, over UDP on 127.0.0.1 (issue 14,
// "Tests that must hold" 3): the driver is a node of the same run (the executor's clock is osprey's
// clock, so the emulator's boot time is the true clock offset), fed by the test through its
// attitude_setpoint input with an altitude loop on its own attitude output. The offboard handshake,
// a refused arm with PX4's code and text, the telemetry rates the driver asks for, the TIMESYNC
// offset against the truth, and the offboard-loss failsafe when osprey stops sending. Waits are for
// conditions, with generous timeouts (the machine may be loaded).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "../support/free_port.hpp"
#include "../support/paths.hpp"
#include "osprey/component.hpp"
#include "osprey/core/graph.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/runtime.hpp"
#include "osprey/core/yaml_value.hpp"
#include "osprey/mavlink/px4.hpp"
#include "osprey/messages/attitude_setpoint.hpp"
#include "osprey/messages/autopilot.hpp"
#include "osprey/messages/imu.hpp"
#include "osprey/messages/pose.hpp"
#include "osprey/multibody/loader.hpp"
#include "osprey/multibody/model.hpp"
#include "osprey/multibody/thrust_curve.hpp"
#include "osprey/port.hpp"
#include "osprey/transport/udp.hpp"

namespace osprey::test {
namespace {

namespace px4 = osprey::mavlink::px4;
using msg::VehicleStatus;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

constexpr std::int64_t kOffboard = px4::custom_mode(px4::MainMode::Offboard);
constexpr std::int64_t kLoiter = px4::custom_mode(px4::MainMode::Auto, px4::AutoSubMode::Loiter);

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// sitl_vehicle.yaml (plant + emulator) plus a px4 driver node `fc` on the emulator's port, run in
/// real time on another thread; the test holds ports on the driver's inputs and outputs.
class Sitl {
 public:
  Sitl(std::vector<std::string> overrides, const std::string& driver_params) : loader_({built_plugins()}) {
    const std::uint16_t port = free_udp_port();
    overrides.push_back("autopilot.url=udp://127.0.0.1:" + std::to_string(port));
    overrides.push_back("duration=60");
    GraphSpec spec = parse_graph(source_dir() / "configs/graphs/sitl_vehicle.yaml", overrides);
    NodeSpec fc;
    fc.name = "fc";
    fc.plugin = "px4";
    fc.rate_hz = 250.0;
    fc.params = load_yaml_string(
        "{url: 'udp://127.0.0.1:0?remote=127.0.0.1:" + std::to_string(port) + "', " + driver_params + "}",
        "the test's driver node");
    spec.nodes.push_back(std::move(fc));
    RunOptions options;
    options.log_to_stderr = false;
    options.real_time = true;
    runtime_.emplace(validate_graph(std::move(spec), loader_), loader_, options);
    const Component* driver = runtime_->node("fc");
    const Component* plant = runtime_->node("plant");
    connect_in(*driver, "attitude_setpoint", setpoint);
    connect_in(*driver, "command", command);
    connect_out(*driver, "autopilot", status, 4);
    connect_out(*driver, "attitude", pose, 4096);
    connect_out(*driver, "imu", imu, 4096);
    connect_out(*plant, "imu", plant_imu, 8192);

    multibody::Model model(multibody::load_model(source_dir() / "configs/models/quadrotor_arm.yaml"));
    mass_ = model.total_mass();
    curve_.emplace(multibody::ThrustCurve::collective(model));
    thread_ = std::thread([this] { result_ = runtime_->run(); });
  }
  ~Sitl() {
    stop();
    // Before the nodes and their libraries go: the messages held here are theirs.
    for (InputBase* in : {static_cast<InputBase*>(&status), static_cast<InputBase*>(&pose),
                          static_cast<InputBase*>(&imu), static_cast<InputBase*>(&plant_imu)})
      in->clear();
  }
  Sitl(const Sitl&) = delete;
  Sitl& operator=(const Sitl&) = delete;

  const RunResult& stop() {
    if (thread_.joinable()) {
      runtime_->request_stop("test done");
      thread_.join();
    }
    return result_;
  }
  const Value& report(const std::string& node, const std::string& key) const {
    const Value* n = result_.reports.find(node);
    if (!n || !n->find(key)) throw std::logic_error("no report " + node + "." + key);
    return *n->find(key);
  }

  /// Every 2 ms until `condition` or `timeout`: takes the driver's attitude output and, while
  /// `streaming`, publishes a level setpoint with the thrust of an altitude loop towards `altitude`.
  bool wait(const std::function<bool()>& condition, std::chrono::milliseconds timeout) {
    const auto end = Clock::now() + timeout;
    while (Clock::now() < end) {
      tick();
      if (condition()) return true;
      std::this_thread::sleep_for(2ms);
    }
    return false;
  }
  void keep(std::chrono::milliseconds duration, const std::function<void()>& each) {
    const auto end = Clock::now() + duration;
    while (Clock::now() < end) {
      tick();
      each();
      std::this_thread::sleep_for(2ms);
    }
  }

  std::shared_ptr<const VehicleStatus> state() const { return status.latest(); }
  int engage_state() const {
    const auto s = state();
    return s ? s->engage_state : -1;
  }
  bool has_height() const { return start_z_.has_value(); }
  double height() const { return height_; }

  PortOwner owner;
  OutputPort<msg::VehicleAttitudeSetpoint> setpoint{owner, "to_attitude_setpoint"};
  OutputPort<msg::VehicleCommand> command{owner, "to_command"};
  InputPort<VehicleStatus> status{owner, "from_autopilot"};
  InputPort<msg::Pose> pose{owner, "from_attitude"};
  InputPort<msg::Imu> imu{owner, "from_imu"};
  InputPort<msg::Imu> plant_imu{owner, "from_plant_imu"};
  bool streaming = false;
  double altitude = 1.0;
  std::size_t poses = 0;
  Clock::time_point last_setpoint{};

 private:
  static void connect_in(const Component& node, const std::string& name, OutputBase& from) {
    auto* in = dynamic_cast<InputBase*>(node.find_port(name));
    if (!in) throw std::logic_error("no input " + name);
    from.connect(*in);
  }
  static void connect_out(const Component& node, const std::string& name, InputBase& to, std::size_t depth) {
    auto* out = dynamic_cast<OutputBase*>(node.find_port(name));
    if (!out) throw std::logic_error("no output " + name);
    to.set_depth(depth);
    out->connect(to);
  }

  void tick() {
    // The height from the driver's attitude output (PX4's LOCAL_POSITION_NED, world ENU), the
    // vertical speed over the last 100 ms of it, on the messages' stamps (osprey's clock: the
    // test's own loop may run late on a loaded machine); a small integral for the thrust model.
    while (const auto p = pose.take()) {
      ++poses;
      if (!start_z_) start_z_ = p->position.z();
      height_ = p->position.z() - *start_z_;
      history_.emplace_back(to_seconds(p->stamp), height_);
    }
    while (history_.size() > 2 && history_.back().first - history_[1].first > 0.1) history_.pop_front();
    if (!streaming || Clock::now() - last_setpoint < 4ms) return;
    const double dt_loop = std::min(0.05, std::chrono::duration<double>(Clock::now() - last_setpoint).count());
    last_setpoint = Clock::now();
    double thrust = 0.0;
    if (start_z_ && history_.size() >= 2) {
      const double dt = history_.back().first - history_.front().first;
      const double v_up = dt > 0.02 ? (history_.back().second - history_.front().second) / dt : 0.0;
      if (std::abs(altitude - height_) < 0.3)
        integral_ = std::clamp(integral_ + 0.5 * (altitude - height_) * dt_loop, -1.0, 1.0);
      const double a = std::clamp(2.0 * (altitude - height_) - 2.5 * v_up + integral_, -3.0, 3.0);
      thrust = curve_->command(mass_ * (9.81 + a));
    }
    msg::VehicleAttitudeSetpoint sp;  // level, heading osprey's +x (where the vehicle starts)
    sp.thrust = thrust;
    setpoint.publish(sp);
  }

  PluginLoader loader_;
  std::optional<Runtime> runtime_;
  std::thread thread_;
  RunResult result_;
  double mass_ = 0;
  std::optional<multibody::ThrustCurve> curve_;
  std::optional<double> start_z_;
  double height_ = 0;
  std::deque<std::pair<double, double>> history_;  // (stamp [s], height [m])
  double integral_ = 0;
};

TEST(Px4DriverEmulator, EngagesOffboardAndArmsWithEveryCommandAccepted) {
  Sitl sitl({}, "engage: auto");
  ASSERT_TRUE(sitl.wait([&] { return sitl.state() && sitl.state()->connected; }, 15s)) << "no HEARTBEAT";
  EXPECT_EQ(sitl.state()->custom_mode, kLoiter);  // the emulator boots in AUTO.LOITER, disarmed
  EXPECT_FALSE(sitl.state()->armed);
  EXPECT_EQ(sitl.engage_state(), VehicleStatus::kStreaming);  // nothing streamed yet
  sitl.streaming = true;
  const auto streamed = Clock::now();
  ASSERT_TRUE(sitl.wait([&] { return sitl.engage_state() == VehicleStatus::kEngaged; }, 10s))
      << "engage state " << sitl.engage_state() << ", last command " << sitl.state()->last_command << " result "
      << sitl.state()->last_result;
  // PX4's rule: more than 1 s of setpoints before OFFBOARD; then the HEARTBEAT shows it.
  EXPECT_GT(since(streamed), 1.0);
  const auto s = sitl.state();
  EXPECT_TRUE(s->connected);
  EXPECT_TRUE(s->armed);
  EXPECT_TRUE(s->offboard);
  EXPECT_EQ(s->custom_mode, kOffboard);
  EXPECT_EQ(s->system_status, static_cast<int>(px4::SystemState::Active));
  EXPECT_EQ(s->last_command, px4::kCmdComponentArmDisarm);
  EXPECT_EQ(s->last_result, static_cast<int>(px4::Result::Accepted));
  EXPECT_EQ(s->commands_refused, 0);
  // It flies on the driver's setpoints.
  ASSERT_TRUE(sitl.wait([&] { return sitl.height() > 0.5; }, 10s)) << "no lift-off: height " << sitl.height();

  const RunResult& r = sitl.stop();
  EXPECT_EQ(r.stop_reason.rfind("test done", 0), 0u) << r.stop_reason;
  EXPECT_EQ(sitl.report("fc", "commands_refused").as_int(), 0);
  EXPECT_EQ(sitl.report("fc", "bad_crc").as_int(), 0);
  EXPECT_EQ(sitl.report("fc", "frames_refused").as_int(), 0);
  EXPECT_EQ(sitl.report("fc", "engage_state").as_string(), "engaged (armed, OFFBOARD)");
  // 6 SET_MESSAGE_INTERVAL, DO_SET_MODE, ARM: each answered at the first attempt.
  EXPECT_EQ(sitl.report("fc", "commands_sent").as_int(), 8);
  EXPECT_EQ(sitl.report("autopilot", "commands").as_int(), 8);
  EXPECT_EQ(sitl.report("autopilot", "final_mode").as_string(), "OFFBOARD");
  EXPECT_TRUE(sitl.report("autopilot", "armed").as_bool());
  EXPECT_EQ(sitl.report("autopilot", "frames_refused").as_int(), 0);
}

TEST(Px4DriverEmulator, ARefusedArmIsReportedWithPx4sCodeAndText) {
  Sitl sitl({"autopilot.refuse_arm=battery below the arming threshold"}, "engage: auto");
  sitl.streaming = true;
  ASSERT_TRUE(sitl.wait([&] { return sitl.engage_state() == VehicleStatus::kFailed; }, 15s))
      << "engage state " << sitl.engage_state();
  auto s = sitl.state();
  EXPECT_EQ(s->last_command, px4::kCmdComponentArmDisarm);
  EXPECT_EQ(s->last_result, static_cast<int>(px4::Result::Denied));
  EXPECT_EQ(s->commands_refused, 1);
  EXPECT_TRUE(s->offboard);  // OFFBOARD was accepted, the arm was not
  // It does not claim armed, now or later (HEARTBEATs keep coming).
  bool ever_armed = false;
  sitl.keep(1500ms, [&] { ever_armed = ever_armed || sitl.state()->armed; });
  EXPECT_FALSE(ever_armed);
  EXPECT_EQ(sitl.engage_state(), VehicleStatus::kFailed);  // no retry of a refusal by itself
  const RunResult& r = sitl.stop();
  EXPECT_EQ(r.stop_reason.rfind("test done", 0), 0u) << r.stop_reason;
  EXPECT_EQ(sitl.report("fc", "last_refusal").as_string(),
            "COMPONENT_ARM_DISARM: DENIED (Arming denied: battery below the arming threshold)");
  EXPECT_EQ(sitl.report("fc", "commands_refused").as_int(), 1);
  EXPECT_EQ(sitl.report("fc", "engage_state").as_string(), "failed");
  EXPECT_FALSE(sitl.report("autopilot", "armed").as_bool());
}

TEST(Px4DriverEmulator, TelemetryComesAtTheRatesTheDriverAsksForOnOspreysClock) {
  // Not the emulator's defaults (50 Hz IMU and attitude): the driver's request must take effect.
  // TIMESYNC at the driver's default period (1 s; four quick samples first).
  Sitl sitl({}, "rates: {HIGHRES_IMU: 100, ATTITUDE_QUATERNION: 40}");
  ASSERT_TRUE(sitl.wait([&] { return sitl.state() && sitl.state()->clock_synced; }, 15s)) << "no TIMESYNC";
  sitl.keep(1000ms, [] {});  // the SET_MESSAGE_INTERVALs answered, the filter's window filled
  while (sitl.imu.take()) {}
  sitl.plant_imu.clear();
  const std::size_t poses_before = sitl.poses;
  const auto start = Clock::now();
  std::vector<std::shared_ptr<const msg::Imu>> imus;
  sitl.keep(3000ms, [&] {
    while (auto m = sitl.imu.take()) imus.push_back(std::move(m));
  });
  const double window = since(start);
  const double imu_rate = static_cast<double>(imus.size()) / window;
  const double attitude_rate = static_cast<double>(sitl.poses - poses_before) / window;
  std::printf("[ measured ] HIGHRES_IMU %.1f Hz (asked 100), ATTITUDE_QUATERNION %.1f Hz (asked 40)\n", imu_rate,
              attitude_rate);
  EXPECT_NEAR(imu_rate, 100.0, 20.0);
  EXPECT_NEAR(attitude_rate, 40.0, 8.0);

  // Each IMU sample through the driver carries osprey's clock: matched by value with the plant's
  // sample, its stamp (HIGHRES_IMU.time_usec, the sample's time on the emulator's boot clock, less
  // the driver's offset estimate) is the plant's within the clock error and the microsecond of
  // time_usec.
  std::vector<std::shared_ptr<const msg::Imu>> truth;
  while (auto m = sitl.plant_imu.take()) truth.push_back(std::move(m));
  std::vector<double> lags;
  for (const auto& d : imus)
    for (const auto& p : truth)
      if ((p->linear_acceleration - d->linear_acceleration).norm() < 1e-4 &&
          (p->angular_velocity - d->angular_velocity).norm() < 1e-5) {
        lags.push_back(to_seconds(d->stamp - p->stamp));
        break;
      }
  ASSERT_GT(lags.size(), imus.size() / 2) << "IMU samples not matched with the plant's";
  std::sort(lags.begin(), lags.end());
  const double median = lags[lags.size() / 2];
  std::printf("[ measured ] IMU stamp through the driver - plant stamp: min %.3f ms, median %.3f ms, max %.3f ms\n",
              lags.front() * 1e3, median * 1e3, lags.back() * 1e3);
  EXPECT_GT(lags.front(), -1e-3);
  EXPECT_LT(lags.back(), 1e-3);
  EXPECT_LT(std::abs(median), 1e-3);

  const double estimate = sitl.state()->clock_offset_s;
  const RunResult& r = sitl.stop();
  EXPECT_EQ(r.stop_reason.rfind("test done", 0), 0u) << r.stop_reason;
  // autopilot clock - osprey clock: the emulator's time is the executor's since its boot.
  const double truth_offset = -sitl.report("autopilot", "boot_time_s").as_double();
  const double reported = sitl.report("fc", "clock_offset_s").as_double();
  std::printf("[ measured ] clock offset: true %.6f s, estimated %.6f s (error %.3f ms, rtt %.3f ms)\n", truth_offset,
              reported, (reported - truth_offset) * 1e3, sitl.report("fc", "clock_rtt_s").as_double() * 1e3);
  EXPECT_NEAR(reported, truth_offset, 1e-3);
  EXPECT_NEAR(estimate, truth_offset, 1e-3);
  EXPECT_GE(sitl.report("autopilot", "timesync_replies").as_int(), 8);
}

TEST(Px4DriverEmulator, WhenOspreyStopsSendingTheEmulatorHoldsAndDoesNotReengage) {
  Sitl sitl({"autopilot.offboard_loss_action=hold"}, "engage: auto");
  sitl.streaming = true;
  ASSERT_TRUE(sitl.wait([&] { return sitl.engage_state() == VehicleStatus::kEngaged; }, 15s))
      << "engage state " << sitl.engage_state();
  ASSERT_TRUE(sitl.wait([&] { return std::abs(sitl.height() - 1.0) < 0.25; }, 12s)) << "height " << sitl.height();
  sitl.keep(1000ms, [] {});
  ASSERT_NEAR(sitl.height(), 1.0, 0.3) << "not hovering";

  // osprey stops sending: COM_OF_LOSS_T (1 s) later the emulator leaves OFFBOARD for AUTO.LOITER,
  // which the driver sees on the next HEARTBEAT (1 Hz).
  sitl.streaming = false;
  const auto stopped = sitl.last_setpoint;
  ASSERT_TRUE(sitl.wait([&] { return sitl.state()->custom_mode == kLoiter; }, 5s));
  const double delay = std::chrono::duration<double>(Clock::now() - stopped).count();
  std::printf("[ measured ] last setpoint to AUTO.LOITER in the driver's status: %.3f s\n", delay);
  EXPECT_GT(delay, 0.95) << "the failsafe came before COM_OF_LOSS_T";
  EXPECT_LT(delay, 1.0 + 1.0 + 0.8) << "COM_OF_LOSS_T + a HEARTBEAT period + margin";
  auto s = sitl.state();
  EXPECT_FALSE(s->offboard);
  EXPECT_TRUE(s->armed);
  EXPECT_EQ(s->engage_state, VehicleStatus::kDisengaged);
  EXPECT_EQ(s->system_status, static_cast<int>(px4::SystemState::Critical));

  // The setpoints come back (towards 2 m, were they followed): the emulator stays in hold, the
  // driver does not re-engage by itself, and the vehicle holds its height.
  sitl.altitude = 2.0;
  sitl.streaming = true;
  double min_h = 10, max_h = -10;
  bool reengaged = false;
  sitl.keep(2500ms, [&] {
    min_h = std::min(min_h, sitl.height());
    max_h = std::max(max_h, sitl.height());
    const auto st = sitl.state();
    reengaged =
        reengaged || st->offboard || st->custom_mode != kLoiter || st->engage_state != VehicleStatus::kDisengaged;
  });
  std::printf("[ measured ] height in hold: %.3f .. %.3f m\n", min_h, max_h);
  EXPECT_FALSE(reengaged);
  EXPECT_TRUE(sitl.state()->armed);
  EXPECT_GT(min_h, 0.5);
  EXPECT_LT(max_h, 1.5);

  const RunResult& r = sitl.stop();
  EXPECT_EQ(r.stop_reason.rfind("test done", 0), 0u) << r.stop_reason;
  EXPECT_EQ(sitl.report("autopilot", "failsafes").as_int(), 1);
  EXPECT_EQ(sitl.report("autopilot", "final_mode").as_string(), "AUTO.LOITER");
  EXPECT_EQ(sitl.report("fc", "engage_state").as_string(), "disengaged");
  EXPECT_EQ(sitl.report("fc", "link_losses").as_int(), 0);
}

}  // namespace
}  // namespace osprey::test
