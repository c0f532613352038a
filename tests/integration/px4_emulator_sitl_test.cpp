// The PX4 emulator in configs/graphs/sitl_vehicle.yaml (the MuJoCo plant behind it), in real time,
// against a scripted MAVLink peer in the test over UDP on 127.0.0.1 (the shared codec and
// transport, free ports): the peer streams SET_ATTITUDE_TARGET with an altitude loop of its own on
// LOCAL_POSITION_NED, switches to OFFBOARD and arms; the vehicle lifts off and holds its attitude;
// when the peer stops, the emulator's failsafe holds (or lands and disarms) and does not re-engage.
// Also: TIMESYNC over loopback, and the link on a pseudo-terminal opened as a serial port with a
// requested stream rate measured. Waits are for conditions, with generous timeouts (the machine
// may be loaded).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "../support/paths.hpp"
#include "osprey/core/graph.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/runtime.hpp"
#include "osprey/geometry/lie.hpp"
#include "osprey/mavlink/encoder.hpp"
#include "osprey/mavlink/parser.hpp"
#include "osprey/mavlink/px4.hpp"
#include "osprey/multibody/loader.hpp"
#include "osprey/multibody/model.hpp"
#include "osprey/multibody/thrust_curve.hpp"
#include "osprey/transport/udp.hpp"

namespace osprey::test {
namespace {

namespace mav = osprey::mavlink;
namespace px4 = osprey::mavlink::px4;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

constexpr std::uint32_t kOffboard = px4::custom_mode(px4::MainMode::Offboard);
constexpr std::uint32_t kLoiter = px4::custom_mode(px4::MainMode::Auto, px4::AutoSubMode::Loiter);
constexpr std::uint32_t kLand = px4::custom_mode(px4::MainMode::Auto, px4::AutoSubMode::Land);

/// The companion's side: a UDP socket on a free port, the codec, what came back.
class Peer {
 public:
  explicit Peer(const std::string& url = "udp://127.0.0.1:0") : transport_(transport::open_transport(url)) {
    multibody::Model model(multibody::load_model(source_dir() / "configs/models/quadrotor_arm.yaml"));
    mass_ = model.total_mass();
    curve_.emplace(multibody::ThrustCurve::collective(model));
  }
  std::uint16_t port() const { return dynamic_cast<const transport::UdpTransport&>(*transport_).local_port(); }

  void poll() {
    std::array<std::uint8_t, 2048> buffer{};
    while (const std::size_t n = transport_->read(buffer)) {
      std::span<const std::uint8_t> in(buffer.data(), n);
      while (const mav::Frame* f = parser_.next(in)) take(*f);
      if (transport_->message_boundaries())
        while (const mav::Frame* f = parser_.finish()) take(*f);
    }
  }
  template <class M>
  void send(const M& m) {
    std::array<std::uint8_t, mav::kMaxFrameLength> buffer{};
    const std::size_t n = encoder_.encode(m, buffer);
    transport_->write(std::span<const std::uint8_t>(buffer.data(), n));
  }
  void command(std::uint16_t cmd, float p1, float p2 = 0, float p3 = 0) {
    mav::CommandLong c;
    c.command = cmd;
    c.param1 = p1;
    c.param2 = p2;
    c.param3 = p3;
    c.target_system = 1;
    c.target_component = 1;
    send(c);
  }
  /// Sends `cmd` until its ACK arrives (a lost datagram is resent), returns the result.
  std::optional<std::uint8_t> command_acked(std::uint16_t cmd, float p1, float p2 = 0, float p3 = 0) {
    for (int attempt = 0; attempt < 5; ++attempt) {
      const std::size_t before = acks.size();
      command(cmd, p1, p2, p3);
      const auto found = [&]() -> std::optional<std::uint8_t> {
        for (std::size_t i = before; i < acks.size(); ++i)
          if (acks[i].command == cmd) return acks[i].result;
        return std::nullopt;
      };
      if (wait([&] { return found().has_value(); }, 2s)) return found();
    }
    return std::nullopt;
  }

  /// SET_ATTITUDE_TARGET: level, heading north, the thrust of an altitude loop towards `altitude`
  /// [m above the start] on the emulator's LOCAL_POSITION_NED.
  void stream_setpoint() {
    if (!streaming || Clock::now() - last_sent_ < 20ms) return;
    last_sent_ = Clock::now();
    double thrust = 0.0;
    if (position && start_z) {
      const double up = *start_z - position->z, v_up = -position->vz;
      const double a = std::clamp(2.0 * (altitude - up) - 2.5 * v_up, -3.0, 3.0);
      thrust = curve_->command(mass_ * (9.81 + a));
    }
    mav::SetAttitudeTarget s;
    s.time_boot_ms = 0;
    s.q = {1, 0, 0, 0};
    s.thrust = static_cast<float>(thrust);
    s.target_system = 1;
    s.target_component = 1;
    s.type_mask = px4::kIgnoreBodyRollRate | px4::kIgnoreBodyPitchRate | px4::kIgnoreBodyYawRate;
    send(s);
    ++setpoints_sent;
  }

  /// Polls (and streams) every 2 ms until `condition` or `timeout`.
  bool wait(const std::function<bool()>& condition, std::chrono::milliseconds timeout) {
    const auto end = Clock::now() + timeout;
    while (Clock::now() < end) {
      poll();
      stream_setpoint();
      if (condition()) return true;
      std::this_thread::sleep_for(2ms);
    }
    return false;
  }
  /// Waits on the socket (no sleep: the reception time is the arrival's) until `condition`.
  bool wait_reply(const std::function<bool()>& condition, std::chrono::milliseconds timeout) {
    const auto end = Clock::now() + timeout;
    while (Clock::now() < end) {
      transport_->wait_readable(1ms);
      poll();
      if (condition()) return true;
    }
    return false;
  }
  /// Polls (and streams) for `duration`, calling `each` after every poll.
  void keep(std::chrono::milliseconds duration, const std::function<void()>& each) {
    const auto end = Clock::now() + duration;
    while (Clock::now() < end) {
      poll();
      stream_setpoint();
      each();
      std::this_thread::sleep_for(2ms);
    }
  }

  double height() const { return *start_z - position->z; }
  bool armed() const { return heartbeat && (heartbeat->base_mode & px4::kModeFlagSafetyArmed); }
  /// Tilt of the last ATTITUDE_QUATERNION [rad].
  double tilt() const {
    const double x = attitude->q2, y = attitude->q3;
    return std::acos(std::clamp(1.0 - 2.0 * (x * x + y * y), -1.0, 1.0));
  }
  /// Heading of the last ATTITUDE_QUATERNION (NED, ZYX) [rad].
  double yaw() const {
    return geometry::yaw_from_wxyz(Eigen::Vector4d(attitude->q1, attitude->q2, attitude->q3, attitude->q4));
  }
  bool has_text(const std::string& text) const {
    for (const auto& t : texts)
      if (t.first == text) return true;
    return false;
  }
  std::optional<Clock::time_point> text_time(const std::string& text) const {
    for (const auto& t : texts)
      if (t.first == text) return t.second;
    return std::nullopt;
  }

  std::optional<mav::Heartbeat> heartbeat;
  std::size_t heartbeats = 0;
  std::size_t attitudes = 0;
  std::optional<mav::LocalPositionNed> position;
  std::optional<float> start_z;
  std::optional<mav::AttitudeQuaternion> attitude;
  std::optional<mav::ExtendedSysState> extended;
  std::vector<mav::CommandAck> acks;
  std::vector<std::pair<std::string, Clock::time_point>> texts;
  /// TIMESYNC replies: the emulator's time, our request time echoed, our time at reception [ns].
  struct Sync {
    std::int64_t tc1, ts1, received;
  };
  std::vector<Sync> timesync;
  static std::int64_t now_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
  }
  bool streaming = false;
  double altitude = 1.0;
  std::size_t setpoints_sent = 0;

 private:
  void take(const mav::Frame& f) {
    if (f.system_id != 1 || f.component_id != 1) return;
    if (auto m = mav::decode<mav::Heartbeat>(f)) {
      heartbeat = *m;
      ++heartbeats;
    } else if (auto p = mav::decode<mav::LocalPositionNed>(f)) {
      position = *p;
      if (!start_z) start_z = p->z;
    } else if (auto a = mav::decode<mav::AttitudeQuaternion>(f)) {
      attitude = *a;
      ++attitudes;
    } else if (auto e = mav::decode<mav::ExtendedSysState>(f)) {
      extended = *e;
    } else if (auto k = mav::decode<mav::CommandAck>(f)) {
      acks.push_back(*k);
    } else if (auto y = mav::decode<mav::Timesync>(f)) {
      if (y->tc1 != 0) timesync.push_back({y->tc1, y->ts1, now_ns()});
    } else if (auto t = mav::decode<mav::Statustext>(f)) {
      texts.emplace_back(std::string(t->text_view()), Clock::now());
    }
  }

  std::unique_ptr<transport::ByteTransport> transport_;
  mav::Parser parser_;
  mav::Encoder encoder_{255, 190};
  Clock::time_point last_sent_{};
  double mass_ = 0;
  std::optional<multibody::ThrustCurve> curve_;
};

/// sitl_vehicle.yaml in real time on another thread, the emulator sending to the peer's port.
class Vehicle {
 public:
  Vehicle(const Peer& peer, const std::string& loss_action)
      : Vehicle({"autopilot.url=udp://127.0.0.1:0?remote=127.0.0.1:" + std::to_string(peer.port()),
                 "autopilot.offboard_loss_action=" + loss_action}) {}
  explicit Vehicle(std::vector<std::string> overrides, const std::filesystem::path& out = {})
      : loader_({built_plugins()}) {
    RunOptions options;
    options.log_to_stderr = false;
    options.real_time = true;
    options.output_dir = out;
    overrides.push_back("duration=120");
    runtime_.emplace(validate_graph(parse_graph(source_dir() / "configs/graphs/sitl_vehicle.yaml", overrides), loader_),
                     loader_, options);
    thread_ = std::thread([this] { result_ = runtime_->run(); });
  }
  ~Vehicle() { stop(); }
  const RunResult& stop() {
    if (thread_.joinable()) {
      runtime_->request_stop("test done");
      thread_.join();
    }
    return result_;
  }

 private:
  PluginLoader loader_;
  std::optional<Runtime> runtime_;
  std::thread thread_;
  RunResult result_;
};

/// Connects, streams, switches to offboard, arms, climbs to 1 m and holds it level for 2 s.
void take_off(Peer& peer) {
  ASSERT_TRUE(peer.wait([&] { return peer.heartbeat.has_value(); }, 15s)) << "no HEARTBEAT from the emulator";
  EXPECT_EQ(peer.heartbeat->autopilot, px4::kAutopilotPx4);
  EXPECT_EQ(peer.heartbeat->custom_mode, kLoiter);
  ASSERT_EQ(peer.command_acked(px4::kCmdSetMessageInterval, 32, 20'000), 0) << "LOCAL_POSITION_NED at 50 Hz";
  ASSERT_TRUE(peer.wait([&] { return peer.position.has_value() && peer.attitude.has_value(); }, 5s));
  // The plant faces osprey's +x (East): PX4's heading 90 degrees.
  EXPECT_NEAR(peer.yaw(), M_PI / 2, 0.05);

  // Offboard before the stream: refused.
  ASSERT_EQ(peer.command_acked(px4::kCmdDoSetMode, px4::kModeFlagCustomModeEnabled, 6),
            static_cast<std::uint8_t>(px4::Result::TemporarilyRejected));
  peer.streaming = true;
  peer.keep(1500ms, [] {});
  ASSERT_EQ(peer.command_acked(px4::kCmdDoSetMode, px4::kModeFlagCustomModeEnabled, 6),
            static_cast<std::uint8_t>(px4::Result::Accepted));
  ASSERT_EQ(peer.command_acked(px4::kCmdComponentArmDisarm, 1), static_cast<std::uint8_t>(px4::Result::Accepted));
  ASSERT_TRUE(peer.wait([&] { return peer.armed() && peer.heartbeat->custom_mode == kOffboard; }, 3s));

  ASSERT_TRUE(peer.wait([&] { return peer.height() > 0.8; }, 15s)) << "no lift-off: height " << peer.height() << " m";
  ASSERT_TRUE(peer.wait([&] { return std::abs(peer.height() - 1.0) < 0.15; }, 10s)) << "height " << peer.height();
  double max_tilt = 0, min_h = 10, max_h = -10;
  peer.keep(2000ms, [&] {
    if (peer.attitude) max_tilt = std::max(max_tilt, peer.tilt());
    min_h = std::min(min_h, peer.height());
    max_h = std::max(max_h, peer.height());
  });
  EXPECT_LT(max_tilt, 10.0 * M_PI / 180.0) << "attitude not held level";
  EXPECT_NEAR(peer.yaw(), 0.0, 0.1) << "the setpoint's heading (north) not reached";
  EXPECT_GT(min_h, 0.7);
  EXPECT_LT(max_h, 1.3);
  ASSERT_EQ(peer.extended->landed_state, static_cast<std::uint8_t>(px4::LandedState::InAir));
}

TEST(Px4EmulatorSitl, TimesyncGivesTheClockOffsetWithinAMillisecond) {
  Peer peer;
  Vehicle vehicle(peer, "hold");
  ASSERT_TRUE(peer.wait([&] { return peer.heartbeat.has_value(); }, 15s)) << "no HEARTBEAT from the emulator";
  for (int i = 0; i < 60; ++i) {
    mav::Timesync request;
    request.tc1 = 0;
    request.ts1 = Peer::now_ns();
    request.target_system = 1;
    request.target_component = 1;
    const std::size_t before = peer.timesync.size();
    peer.send(request);
    peer.wait_reply([&] { return peer.timesync.size() > before; }, 100ms);  // reads the reply at once
    peer.keep(10ms, [] {});
  }
  ASSERT_GE(peer.timesync.size(), 30u);
  // tc1 is on the clock of the telemetry's time_boot_ms (one boot clock).
  ASSERT_TRUE(peer.attitude.has_value());
  EXPECT_NEAR(static_cast<double>(peer.timesync.back().tc1) * 1e-6, static_cast<double>(peer.attitude->time_boot_ms),
              100.0);
  EXPECT_GT(peer.timesync.front().tc1, 0);
  // offset = emulator - peer, at the midpoint of the round trip; its error is at most RTT / 2.
  std::vector<std::pair<std::int64_t, double>> samples;  // (rtt, offset) [ns]
  for (const auto& y : peer.timesync)
    samples.emplace_back(y.received - y.ts1,
                         static_cast<double>(y.tc1) - 0.5 * static_cast<double>(y.ts1 + y.received));
  std::sort(samples.begin(), samples.end());
  ASSERT_GE(samples.size(), 5u);
  const double best_rtt = static_cast<double>(samples[0].first);
  EXPECT_LT(best_rtt, 2e6) << "best round trip [ns]";
  // The five best round trips give offsets within 1 ms of each other.
  double lo = samples[0].second, hi = samples[0].second;
  for (std::size_t i = 1; i < 5; ++i) {
    lo = std::min(lo, samples[i].second);
    hi = std::max(hi, samples[i].second);
  }
  EXPECT_LT(hi - lo, 1e6) << "offset spread [ns]";
  const RunResult& r = vehicle.stop();
  EXPECT_GE(r.reports.find("autopilot")->find("timesync_replies")->as_int(), 30);
}

TEST(Px4EmulatorSitl, AnswersOnAPseudoTerminalAsOnASerialPort) {
  TempDir out;
  Vehicle vehicle({"autopilot.url=pty"}, out.path());
  const std::filesystem::path file = out.path() / "autopilot.serial_device";
  const auto end = Clock::now() + 15s;
  while (!std::filesystem::exists(file) && Clock::now() < end) std::this_thread::sleep_for(10ms);
  ASSERT_TRUE(std::filesystem::exists(file)) << "the emulator did not say where its serial port is";
  std::string device;
  std::ifstream(file) >> device;
  ASSERT_EQ(device.rfind("/dev/pts/", 0), 0u) << device;

  Peer peer("serial://" + device + ":921600");
  ASSERT_TRUE(peer.wait([&] { return peer.heartbeat.has_value(); }, 15s)) << "no HEARTBEAT on " << device;
  EXPECT_EQ(peer.heartbeat->custom_mode, kLoiter);
  ASSERT_EQ(peer.command_acked(px4::kCmdSetMessageInterval, 31, 10'000), 0);
  // The requested 100 Hz, measured over 3 s of the receiver's clock (generous bounds: the machine
  // may be loaded, and a late step drops what it cannot catch up).
  peer.keep(200ms, [] {});
  const std::size_t before = peer.heartbeats, attitudes = peer.attitudes;
  const auto start = Clock::now();
  peer.keep(3000ms, [] {});
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  const double rate = static_cast<double>(peer.attitudes - attitudes) / seconds;
  EXPECT_GT(rate, 75.0) << "ATTITUDE_QUATERNION [Hz]";
  EXPECT_LT(rate, 110.0) << "ATTITUDE_QUATERNION [Hz]";
  EXPECT_GE(peer.heartbeats - before, 2u);
  EXPECT_LE(peer.heartbeats - before, 4u);
  const RunResult& r = vehicle.stop();
  EXPECT_EQ(r.stop_reason.rfind("test done", 0), 0u) << r.stop_reason;
  EXPECT_EQ(r.reports.find("autopilot")->find("serial_device")->as_string(), device);
  EXPECT_EQ(r.reports.find("autopilot")->find("frames_refused")->as_int(), 0);
}

/// The run ended by the test's request (not by a failure), one failsafe, the setpoints counted.
void expect_clean_stop(const RunResult& r) {
  EXPECT_EQ(r.stop_reason.rfind("test done", 0), 0u) << r.stop_reason;
  const Value* autopilot = r.reports.find("autopilot");
  ASSERT_NE(autopilot, nullptr);
  ASSERT_NE(autopilot->find("failsafes"), nullptr);
  EXPECT_EQ(autopilot->find("failsafes")->as_int(), 1);
  EXPECT_GT(autopilot->find("setpoints")->as_int(), 100);
  EXPECT_EQ(autopilot->find("frames_refused")->as_int(), 0);
  EXPECT_EQ(r.reports.find("plant")->find("error"), nullptr);
}

TEST(Px4EmulatorSitl, LiftsOffInOffboardAndHoldsWhenTheSetpointsStop) {
  Peer peer;
  Vehicle vehicle(peer, "hold");
  take_off(peer);
  if (HasFatalFailure()) return;

  peer.streaming = false;
  const auto stopped = Clock::now();
  const std::string failsafe = "Failsafe: offboard signal lost, holding";
  ASSERT_TRUE(peer.wait([&] { return peer.has_text(failsafe); }, 6s));
  const double after = std::chrono::duration<double>(*peer.text_time(failsafe) - stopped).count();
  EXPECT_GT(after, 0.9) << "the failsafe came before COM_OF_LOSS_T";
  EXPECT_LT(after, 3.0);
  ASSERT_TRUE(peer.wait([&] { return peer.heartbeat->custom_mode == kLoiter; }, 3s));
  const double held = peer.height();

  // The setpoints come back: the emulator stays in AUTO.LOITER, holding its own position.
  peer.altitude = 2.0;  // (which the peer's setpoints would now climb to, were they followed)
  peer.streaming = true;
  double min_h = 10, max_h = -10;
  bool left_hold = false;
  peer.keep(3000ms, [&] {
    min_h = std::min(min_h, peer.height());
    max_h = std::max(max_h, peer.height());
    left_hold = left_hold || peer.heartbeat->custom_mode != kLoiter;
  });
  EXPECT_FALSE(left_hold) << "offboard re-engaged by itself";
  EXPECT_TRUE(peer.armed());
  EXPECT_GT(min_h, held - 0.3);
  EXPECT_LT(max_h, held + 0.3);

  expect_clean_stop(vehicle.stop());
}

TEST(Px4EmulatorSitl, LandsAndDisarmsWhenTheSetpointsStop) {
  Peer peer;
  Vehicle vehicle(peer, "land");
  take_off(peer);
  if (HasFatalFailure()) return;

  peer.streaming = false;
  ASSERT_TRUE(peer.wait([&] { return peer.has_text("Failsafe: offboard signal lost, landing"); }, 6s));
  ASSERT_TRUE(peer.wait([&] { return peer.heartbeat->custom_mode == kLand; }, 3s));
  // Descending (about 0.7 m/s), then on the ground and disarmed.
  ASSERT_TRUE(peer.wait([&] { return peer.position->vz > 0.4; }, 5s)) << "not descending";
  EXPECT_LT(peer.position->vz, 1.0);
  ASSERT_TRUE(peer.wait([&] { return !peer.armed(); }, 15s)) << "not disarmed: height " << peer.height();
  EXPECT_TRUE(peer.has_text("Disarmed by landing"));
  EXPECT_LT(peer.height(), 0.1);
  ASSERT_TRUE(peer.wait(
      [&] { return peer.extended->landed_state == static_cast<std::uint8_t>(px4::LandedState::OnGround); }, 3s));
  EXPECT_EQ(peer.heartbeat->custom_mode, kLand);

  expect_clean_stop(vehicle.stop());
}

}  // namespace
}  // namespace osprey::test
