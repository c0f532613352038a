// The PX4 emulator's behaviour (plugins/px4_emulator/px4_behavior.hpp) driven with explicit time
// and encoded frames, its replies parsed back: the offboard proof-of-life rule, refused arming and
// modes, COMMAND_ACK codes, message intervals, the offboard-loss failsafe to hold and to land
// without re-engaging, TIMESYNC, mocap ODOMETRY. Deterministic: no clock, no socket.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "osprey/mavlink/encoder.hpp"
#include "osprey/mavlink/parser.hpp"
#include "osprey/mavlink/px4.hpp"
#include "px4_behavior.hpp"

namespace osprey::px4_emulator {
namespace {

namespace mav = osprey::mavlink;
namespace px4 = osprey::mavlink::px4;

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kS = 1'000'000'000;
constexpr std::int64_t kStep = 2 * kMs;  // a 500 Hz control step
constexpr double kDt = 0.002;
constexpr std::uint32_t kOffboard = px4::custom_mode(px4::MainMode::Offboard);
constexpr std::uint32_t kLoiter = px4::custom_mode(px4::MainMode::Auto, px4::AutoSubMode::Loiter);
constexpr std::uint32_t kLand = px4::custom_mode(px4::MainMode::Auto, px4::AutoSubMode::Land);

/// What the emulator sent, parsed back.
class Capture final : public FrameSink {
 public:
  void send(std::span<const std::uint8_t> bytes) override {
    std::span<const std::uint8_t> in = bytes;
    while (const mav::Frame* f = parser_.next(in)) frames.push_back(*f);
    while (const mav::Frame* f = parser_.finish()) frames.push_back(*f);
  }
  template <class M>
  std::vector<M> all() const {
    std::vector<M> out;
    for (const auto& f : frames)
      if (auto m = mav::decode<M>(f)) out.push_back(*m);
    return out;
  }
  template <class M>
  std::size_t count() const {
    return all<M>().size();
  }
  template <class M>
  M last() const {
    const auto v = all<M>();
    if (v.empty()) throw std::runtime_error(std::string("no ") + std::string(M::kInfo.name));
    return v.back();
  }
  std::vector<mav::Frame> frames;
  std::uint64_t refused() const { return parser_.stats().refused_frames(); }

 private:
  mav::Parser parser_;
};

/// The emulator with a companion (255/190) talking to it.
struct Bench {
  explicit Bench(Px4Config config = {})
      : behavior(config, PositionControl(1.5, 9.81, multibody::ThrustCurve(0.3, 40.0)), sink) {}

  template <class M>
  void deliver(const M& m, std::int64_t now, std::uint8_t sys = 255, std::uint8_t comp = 190) {
    mav::Encoder encoder(sys, comp);
    std::array<std::uint8_t, mav::kMaxFrameLength> buffer{};
    const std::size_t n = encoder.encode(m, buffer);
    mav::Parser parser;
    std::span<const std::uint8_t> in(buffer.data(), n);
    const mav::Frame* f = parser.next(in);
    ASSERT_NE(f, nullptr);
    behavior.handle(*f, now);
  }
  void command(std::uint16_t cmd, float p1, float p2, float p3, std::int64_t now, std::uint8_t target = 1) {
    mav::CommandLong c;
    c.command = cmd;
    c.param1 = p1;
    c.param2 = p2;
    c.param3 = p3;
    c.target_system = target;
    c.target_component = 1;
    deliver(c, now);
  }
  void set_offboard(std::int64_t now) { command(px4::kCmdDoSetMode, px4::kModeFlagCustomModeEnabled, 6, 0, now); }
  void arm(std::int64_t now, bool force = false) {
    command(px4::kCmdComponentArmDisarm, 1, force ? px4::kForceArmMagic : 0.0f, 0, now);
  }
  void setpoint(std::int64_t now, float thrust = 0.5f) {
    mav::SetAttitudeTarget s;
    s.q = {1, 0, 0, 0};
    s.thrust = thrust;
    s.target_system = 1;
    s.target_component = 1;
    s.type_mask = px4::kIgnoreBodyRollRate | px4::kIgnoreBodyPitchRate | px4::kIgnoreBodyYawRate;
    deliver(s, now);
  }
  /// Steps [from, to) at 500 Hz; setpoints every `setpoint_period` (0: none).
  void run(std::int64_t from, std::int64_t to, std::int64_t setpoint_period = 0) {
    for (std::int64_t t = from; t < to; t += kStep) {
      if (setpoint_period > 0 && (t - from) % setpoint_period == 0) setpoint(t);
      behavior.update(t, estimate, kDt);
      behavior.setpoint(estimate, kDt);
    }
  }
  mav::CommandAck last_ack() const { return sink.last<mav::CommandAck>(); }

  Capture sink;
  Px4Behavior behavior;
  VehicleEstimate estimate;
};

TEST(Px4Behavior, OffboardNeedsASetpointStreamAboveTwoHertzForMoreThanOneSecond) {
  Bench b;
  b.run(0, 100 * kMs);
  b.set_offboard(100 * kMs);  // no setpoints at all
  EXPECT_EQ(b.last_ack().command, px4::kCmdDoSetMode);
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::TemporarilyRejected));
  EXPECT_EQ(b.sink.last<mav::Statustext>().text_view(), "Switching to Offboard is currently not possible");

  // 10 Hz for 0.9 s: not yet.
  b.run(100 * kMs, 1000 * kMs, 100 * kMs);
  b.set_offboard(1000 * kMs);
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::TemporarilyRejected));
  EXPECT_EQ(b.behavior.custom_mode(), kLoiter);
  // ... for 1.2 s: accepted.
  b.run(1000 * kMs, 1300 * kMs, 100 * kMs);
  b.set_offboard(1300 * kMs);
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Accepted));
  EXPECT_EQ(b.behavior.custom_mode(), kOffboard);
  b.run(1300 * kMs, 2400 * kMs, 100 * kMs);
  EXPECT_EQ(b.sink.last<mav::Heartbeat>().custom_mode, kOffboard);
}

TEST(Px4Behavior, ASlowOrInvalidStreamIsNoProofOfLife) {
  Bench b;
  b.run(0, 3 * kS, 700 * kMs);  // 1.4 Hz for 3 s
  b.set_offboard(3 * kS);
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::TemporarilyRejected));

  // A zero quaternion with the attitude enabled is ignored as a whole.
  Bench z;
  for (std::int64_t t = 0; t < 2 * kS; t += 50 * kMs) {
    mav::SetAttitudeTarget s;
    s.q = {0, 0, 0, 0};
    s.thrust = 0.5f;
    z.deliver(s, t);
    z.behavior.update(t, z.estimate, kDt);
  }
  EXPECT_EQ(z.behavior.counters().setpoints, 0u);
  EXPECT_EQ(z.behavior.counters().setpoints_ignored, 40u);
  z.set_offboard(2 * kS);
  EXPECT_EQ(z.last_ack().result, static_cast<std::uint8_t>(px4::Result::TemporarilyRejected));
}

TEST(Px4Behavior, RefusedArmAnswersDeniedWithTheReason) {
  Px4Config c;
  c.refuse_arm = "battery too low";
  Bench b(c);
  b.run(0, 10 * kMs);
  b.arm(10 * kMs);
  const mav::CommandAck ack = b.last_ack();
  EXPECT_EQ(ack.command, px4::kCmdComponentArmDisarm);
  EXPECT_EQ(ack.result, static_cast<std::uint8_t>(px4::Result::Denied));
  EXPECT_EQ(ack.target_system, 255);
  EXPECT_EQ(ack.target_component, 190);
  const mav::Statustext text = b.sink.last<mav::Statustext>();
  EXPECT_EQ(text.text_view(), "Arming denied: battery too low");
  EXPECT_EQ(text.severity, static_cast<std::uint8_t>(px4::Severity::Critical));
  EXPECT_FALSE(b.behavior.armed());
  b.run(10 * kMs, 1100 * kMs);
  EXPECT_FALSE(b.sink.last<mav::Heartbeat>().base_mode & px4::kModeFlagSafetyArmed);
  // The prearm check shows unhealthy in SYS_STATUS.
  EXPECT_FALSE(b.sink.last<mav::SysStatus>().onboard_control_sensors_health & 268435456u);
  // Forced arming skips the checks, as PX4's 21196.
  b.arm(1100 * kMs, true);
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Accepted));
  EXPECT_TRUE(b.behavior.armed());
}

TEST(Px4Behavior, RefusedOffboardAnswersDeniedWithTheReason) {
  Px4Config c;
  c.refuse_offboard = "test";
  Bench b(c);
  b.run(0, 1500 * kMs, 50 * kMs);
  b.set_offboard(1500 * kMs);
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Denied));
  EXPECT_EQ(b.sink.last<mav::Statustext>().text_view(), "Switching to Offboard denied: test");
  EXPECT_EQ(b.behavior.custom_mode(), kLoiter);
}

TEST(Px4Behavior, EveryCommandIsAcknowledgedWithItsCode) {
  Bench b;
  b.run(0, 10 * kMs);
  const std::size_t before = b.sink.count<mav::CommandAck>();
  b.command(31000, 0, 0, 0, 10 * kMs);  // not a command the emulator knows
  EXPECT_EQ(b.last_ack().command, 31000);
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Unsupported));
  b.command(px4::kCmdDoSetMode, 1, 3, 0, 10 * kMs);  // POSCTL: needs RC
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Denied));
  EXPECT_EQ(b.sink.last<mav::Statustext>().text_view(), "Position: not possible without RC");
  b.command(px4::kCmdDoSetMode, 1, 4, 4, 10 * kMs);  // AUTO.MISSION
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Unsupported));
  b.command(px4::kCmdDoSetMode, 0, 6, 0, 10 * kMs);  // no CUSTOM_MODE_ENABLED
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Unsupported));
  b.command(px4::kCmdDoSetMode, 1, 4, 6, 10 * kMs);  // AUTO.LAND
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Accepted));
  EXPECT_EQ(b.behavior.custom_mode(), kLand);
  b.command(px4::kCmdDoSetMode, 1, 4, 3, 10 * kMs);  // AUTO.LOITER
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Accepted));
  b.arm(10 * kMs);
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Accepted));
  b.arm(10 * kMs);  // again: still accepted
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Accepted));
  b.command(px4::kCmdComponentArmDisarm, 0.5f, 0, 0, 10 * kMs);  // neither arm nor disarm
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Denied));
  // In the air, disarming needs force.
  b.estimate.position_ned.z() = -1.0;
  b.run(10 * kMs, 20 * kMs);
  EXPECT_EQ(b.behavior.landed_state(), px4::LandedState::InAir);
  b.command(px4::kCmdComponentArmDisarm, 0, 0, 0, 20 * kMs);
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Denied));
  EXPECT_EQ(b.sink.last<mav::Statustext>().text_view(), "Disarming denied: not landed");
  b.command(px4::kCmdComponentArmDisarm, 0, px4::kForceArmMagic, 0, 20 * kMs);
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Accepted));
  EXPECT_FALSE(b.behavior.armed());
  EXPECT_EQ(b.sink.count<mav::CommandAck>() - before, 11u);
  // Another system's command gets no answer; SET_MODE is answered as DO_SET_MODE.
  b.command(31000, 0, 0, 0, 20 * kMs, 7);
  EXPECT_EQ(b.sink.count<mav::CommandAck>() - before, 11u);
  mav::SetMode m;
  m.target_system = 1;
  m.base_mode = 1;
  m.custom_mode = kLand;
  b.deliver(m, 20 * kMs);
  EXPECT_EQ(b.last_ack().command, px4::kCmdDoSetMode);
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Accepted));
  EXPECT_EQ(b.behavior.custom_mode(), kLand);
}

TEST(Px4Behavior, HostileCommandParametersAreRefused) {
  Bench b;
  const float nan = std::nanf("");
  for (const float bad : {nan, -1.0f, 1e30f, -1e30f, 31.5f, INFINITY}) {
    b.command(px4::kCmdSetMessageInterval, bad, 10'000, 0, 0);
    EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Denied)) << bad;
    b.command(px4::kCmdRequestMessage, bad, 0, 0, 0);
    EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Denied)) << bad;
    b.command(px4::kCmdDoSetMode, bad, 6, 0, 0);
    EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Unsupported)) << bad;
    b.command(px4::kCmdDoSetMode, 1, bad, 0, 0);
    EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Unsupported)) << bad;
    b.command(px4::kCmdComponentArmDisarm, bad, 0, 0, 0);
    EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Denied)) << bad;
  }
  b.command(px4::kCmdSetMessageInterval, 31, 1e30f, 0, 0);
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Denied));
  b.command(px4::kCmdSetMessageInterval, 31, nan, 0, 0);
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Denied));
  EXPECT_FALSE(b.behavior.armed());
  EXPECT_EQ(b.behavior.custom_mode(), kLoiter);
  EXPECT_EQ(b.behavior.interval_us(Stream::AttitudeQuaternion), 20'000);
}

TEST(Px4Behavior, HeartbeatCarriesPx4ModesAndFlags) {
  Bench b;
  b.run(0, 10 * kMs);
  mav::Heartbeat hb = b.sink.last<mav::Heartbeat>();
  EXPECT_EQ(hb.type, px4::kTypeQuadrotor);
  EXPECT_EQ(hb.autopilot, px4::kAutopilotPx4);
  EXPECT_EQ(hb.custom_mode, kLoiter);
  EXPECT_TRUE(hb.base_mode & px4::kModeFlagCustomModeEnabled);
  EXPECT_FALSE(hb.base_mode & px4::kModeFlagSafetyArmed);
  EXPECT_EQ(hb.system_status, static_cast<std::uint8_t>(px4::SystemState::Standby));
  b.arm(10 * kMs);
  b.run(10 * kMs, 1100 * kMs);
  hb = b.sink.last<mav::Heartbeat>();
  EXPECT_TRUE(hb.base_mode & px4::kModeFlagSafetyArmed);
  EXPECT_EQ(hb.system_status, static_cast<std::uint8_t>(px4::SystemState::Active));
  EXPECT_EQ(b.sink.count<mav::Heartbeat>(), 2u);  // at 0 and 1 s
  EXPECT_EQ(b.sink.refused(), 0u);
}

TEST(Px4Behavior, MessageIntervalsGiveTheRequestedRates) {
  Bench b;
  b.run(0, 2 * kS);
  EXPECT_EQ(b.sink.count<mav::AttitudeQuaternion>(), 100u);  // 50 Hz default
  EXPECT_EQ(b.sink.count<mav::Heartbeat>(), 2u);
  EXPECT_EQ(b.sink.count<mav::HighresImu>(), 100u);
  EXPECT_EQ(b.sink.count<mav::ExtendedSysState>(), 2u);

  b.command(px4::kCmdSetMessageInterval, 31, 10'000, 0, 2 * kS);  // 100 Hz
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Accepted));
  b.command(px4::kCmdSetMessageInterval, 245, 200'000, 0, 2 * kS);  // 5 Hz
  b.command(px4::kCmdSetMessageInterval, 105, -1, 0, 2 * kS);       // off
  b.sink.frames.clear();
  b.run(2 * kS, 4 * kS);
  EXPECT_EQ(b.sink.count<mav::AttitudeQuaternion>(), 200u);
  EXPECT_EQ(b.sink.count<mav::ExtendedSysState>(), 10u);
  EXPECT_EQ(b.sink.count<mav::HighresImu>(), 0u);
  EXPECT_EQ(b.behavior.interval_us(Stream::HighresImu), -1);

  b.command(px4::kCmdSetMessageInterval, 31, 0, 0, 4 * kS);  // back to the default
  b.command(510, 31, 0, 0, 4 * kS);                          // GET_MESSAGE_INTERVAL
  EXPECT_EQ(b.sink.last<mav::MessageInterval>().interval_us, 20'000);
  EXPECT_EQ(b.sink.last<mav::MessageInterval>().message_id, 31);
  b.command(px4::kCmdSetMessageInterval, 9999, 10'000, 0, 4 * kS);  // not streamed here
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Denied));
  b.command(px4::kCmdSetMessageInterval, 31, -5, 0, 4 * kS);
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Denied));
  b.sink.frames.clear();
  b.run(4 * kS, 5 * kS);
  EXPECT_EQ(b.sink.count<mav::AttitudeQuaternion>(), 50u);

  // REQUEST_MESSAGE: the ACK, then the message once.
  b.sink.frames.clear();
  b.command(px4::kCmdRequestMessage, 105, 0, 0, 5 * kS);
  ASSERT_EQ(b.sink.frames.size(), 2u);
  EXPECT_EQ(b.sink.frames[0].message_id, mav::CommandAck::kInfo.id);
  EXPECT_EQ(b.sink.frames[1].message_id, mav::HighresImu::kInfo.id);
}

/// Streams, switches to offboard, arms and climbs to 1 m (the estimate moved by hand).
void take_off(Bench& b) {
  b.run(0, 1200 * kMs, 20 * kMs);
  b.set_offboard(1200 * kMs);
  ASSERT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Accepted));
  b.arm(1200 * kMs);
  ASSERT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Accepted));
  b.estimate.position_ned = Eigen::Vector3d(0.5, -0.2, -1.0);
  b.run(1200 * kMs, 3000 * kMs, 20 * kMs);
  ASSERT_EQ(b.behavior.landed_state(), px4::LandedState::InAir);
  ASSERT_EQ(b.behavior.custom_mode(), kOffboard);
  ASSERT_NEAR(b.behavior.setpoint(b.estimate, kDt)->thrust, 0.5, 1e-6);  // the offboard setpoint
}

TEST(Px4Behavior, OffboardLossHoldsAndDoesNotReengage) {
  Bench b;
  take_off(b);
  // The last setpoint was at 2980 ms: still offboard 0.9 s later, holding 1.1 s later.
  b.run(3000 * kMs, 3880 * kMs);
  EXPECT_EQ(b.behavior.custom_mode(), kOffboard);
  b.run(3880 * kMs, 4100 * kMs);
  EXPECT_EQ(b.behavior.custom_mode(), kLoiter);
  EXPECT_TRUE(b.behavior.failsafe());
  EXPECT_EQ(b.behavior.counters().failsafes, 1u);
  EXPECT_EQ(b.sink.last<mav::Statustext>().text_view(), "Failsafe: offboard signal lost, holding");
  // Holding at its own position: level, the hover thrust.
  const auto sp = b.behavior.setpoint(b.estimate, kDt);
  ASSERT_TRUE(sp);
  EXPECT_NEAR(sp->thrust, PositionControl(1.5, 9.81, multibody::ThrustCurve(0.3, 40.0)).hover_thrust(), 1e-3);
  EXPECT_NEAR(sp->q[0], 1.0, 1e-9);
  // Below the hold point it climbs (more thrust); the setpoints coming back change nothing.
  b.estimate.position_ned.z() = -0.8;
  b.run(4100 * kMs, 7000 * kMs, 20 * kMs);
  EXPECT_EQ(b.behavior.custom_mode(), kLoiter);
  EXPECT_GT(b.behavior.setpoint(b.estimate, kDt)->thrust, sp->thrust);
  EXPECT_EQ(b.sink.last<mav::Heartbeat>().custom_mode, kLoiter);
  EXPECT_EQ(b.sink.last<mav::Heartbeat>().system_status, static_cast<std::uint8_t>(px4::SystemState::Critical));
  EXPECT_TRUE(b.behavior.armed());
  // Only a command re-enters offboard.
  b.set_offboard(7000 * kMs);
  EXPECT_EQ(b.last_ack().result, static_cast<std::uint8_t>(px4::Result::Accepted));
  EXPECT_EQ(b.behavior.custom_mode(), kOffboard);
  EXPECT_FALSE(b.behavior.failsafe());
}

TEST(Px4Behavior, OffboardLossLandsThenDisarmsOnTheGround) {
  Px4Config c;
  c.loss_action = OffboardLossAction::Land;
  Bench b(c);
  take_off(b);
  b.run(3000 * kMs, 4100 * kMs);
  EXPECT_EQ(b.behavior.custom_mode(), kLand);
  EXPECT_EQ(b.sink.last<mav::Statustext>().text_view(), "Failsafe: offboard signal lost, landing");
  EXPECT_EQ(b.behavior.landed_state(), px4::LandedState::Landing);
  // At rest in the air it commands less than the hover thrust (the descent starts).
  const double hover = PositionControl(1.5, 9.81, multibody::ThrustCurve(0.3, 40.0)).hover_thrust();
  EXPECT_LT(b.behavior.setpoint(b.estimate, kDt)->thrust, hover);
  // Descending at 0.7 m/s: still landing (setpoints back on change nothing).
  b.estimate.velocity_ned = Eigen::Vector3d(0, 0, 0.7);
  b.run(4100 * kMs, 5500 * kMs, 20 * kMs);
  EXPECT_TRUE(b.behavior.armed());
  EXPECT_EQ(b.behavior.custom_mode(), kLand);
  // On the ground: no longer descending; disarmed after a second.
  b.estimate.velocity_ned = Eigen::Vector3d::Zero();
  b.estimate.position_ned.z() = 0.0;
  b.run(5500 * kMs, 6400 * kMs);
  EXPECT_TRUE(b.behavior.armed());
  b.run(6400 * kMs, 7200 * kMs);
  EXPECT_FALSE(b.behavior.armed());
  EXPECT_EQ(b.behavior.landed_state(), px4::LandedState::OnGround);
  EXPECT_EQ(b.sink.last<mav::Statustext>().text_view(), "Disarmed by landing");
  b.run(7200 * kMs, 8200 * kMs);
  EXPECT_EQ(b.sink.last<mav::ExtendedSysState>().landed_state, static_cast<std::uint8_t>(px4::LandedState::OnGround));
  EXPECT_EQ(b.behavior.custom_mode(), kLand);
  EXPECT_FALSE(b.behavior.setpoint(b.estimate, kDt));
}

TEST(Px4Behavior, ArmedWithoutTakeoffDisarmsAfterTheTimeout) {
  Bench b;
  b.arm(0);
  b.run(0, 9900 * kMs);
  EXPECT_TRUE(b.behavior.armed());
  b.run(9900 * kMs, 10100 * kMs);
  EXPECT_FALSE(b.behavior.armed());
  EXPECT_EQ(b.sink.last<mav::Statustext>().text_view(), "Disarmed: no takeoff");
}

TEST(Px4Behavior, TimesyncRepliesWithItsTimeAndEchoesTheRequest) {
  Bench b;
  mav::Timesync request;
  request.tc1 = 0;
  request.ts1 = 123'456'789'012;
  b.deliver(request, 5 * kS + 17);
  const mav::Timesync reply = b.sink.last<mav::Timesync>();
  EXPECT_EQ(reply.tc1, 5 * kS + 17);
  EXPECT_EQ(reply.ts1, 123'456'789'012);
  EXPECT_EQ(reply.target_system, 255);
  EXPECT_EQ(reply.target_component, 190);
  // A reply (tc1 != 0) is not answered.
  request.tc1 = 42;
  b.deliver(request, 6 * kS);
  EXPECT_EQ(b.sink.count<mav::Timesync>(), 1u);
  EXPECT_EQ(b.behavior.counters().timesync, 1u);
}

TEST(Px4Behavior, AttitudeTargetEchoesTheSetpointFollowed) {
  Bench b;
  take_off(b);
  mav::SetAttitudeTarget s;
  s.q = {0.9950042f, 0.0998334f, 0.0f, 0.0f};  // 0.2 rad roll
  s.thrust = 0.62f;
  s.type_mask = px4::kIgnoreBodyRollRate | px4::kIgnoreBodyPitchRate | px4::kIgnoreBodyYawRate;
  b.deliver(s, 3000 * kMs);
  b.behavior.setpoint(b.estimate, kDt);
  b.command(px4::kCmdRequestMessage, 83, 0, 0, 3002 * kMs);
  const mav::AttitudeTarget echo = b.sink.last<mav::AttitudeTarget>();
  EXPECT_NEAR(echo.q[1], 0.0998334f, 1e-6);
  EXPECT_NEAR(echo.thrust, 0.62f, 1e-6);
  EXPECT_EQ(echo.type_mask, s.type_mask);
  // thrust_body (THRUST_BODY_SET) is the negated z.
  s.type_mask |= px4::kThrustBodySet;
  s.thrust_body = {0, 0, -0.4f};
  b.deliver(s, 3004 * kMs);
  EXPECT_NEAR(b.behavior.setpoint(b.estimate, kDt)->thrust, 0.4, 1e-6);
}

TEST(Px4Behavior, BodyRateSetpointsBecomeAnAttitudeAheadOfTheEstimate) {
  Bench b;
  take_off(b);
  mav::SetAttitudeTarget s;
  s.type_mask = px4::kIgnoreAttitude;
  s.body_roll_rate = 1.3f;
  s.body_pitch_rate = 0.0f;
  s.body_yaw_rate = 0.4f;
  s.thrust = 0.55f;
  b.deliver(s, 3000 * kMs);
  const auto sp = b.behavior.setpoint(b.estimate, kDt);
  ASSERT_TRUE(sp);
  // 1.3 rad/s over the roll gain 6.5 1/s: 0.2 rad of roll ahead of the (level) estimate.
  EXPECT_NEAR(sp->q[0], std::cos(0.1), 1e-7);  // (1.3f)
  EXPECT_NEAR(sp->q[1], std::sin(0.1), 1e-7);
  EXPECT_NEAR(sp->yaw_rate, 0.4, 1e-6);
  EXPECT_NEAR(sp->thrust, 0.55, 1e-6);
  // Rates without the pitch rate are ignored as a whole.
  s.type_mask = px4::kIgnoreAttitude | px4::kIgnoreBodyPitchRate;
  const std::uint64_t ignored = b.behavior.counters().setpoints_ignored;
  b.deliver(s, 3002 * kMs);
  EXPECT_EQ(b.behavior.counters().setpoints_ignored, ignored + 1);
}

TEST(Px4Behavior, TelemetryCarriesTheEstimate) {
  Bench b;
  b.estimate.position_ned = Eigen::Vector3d(1.0, -2.0, -3.0);
  b.estimate.velocity_ned = Eigen::Vector3d(0.1, 0.2, -0.3);
  b.estimate.q = Eigen::Vector4d(std::cos(0.25), 0, 0, std::sin(0.25));  // 0.5 rad heading
  b.estimate.rates_frd = Eigen::Vector3d(0.01, 0.02, 0.03);
  b.estimate.velocity_frd = Eigen::Vector3d(0.4, 0.5, 0.6);
  b.estimate.accel_frd = Eigen::Vector3d(0.0, 0.0, -9.81);
  b.run(0, 100 * kMs);
  const auto p = b.sink.last<mav::LocalPositionNed>();
  EXPECT_FLOAT_EQ(p.x, 1.0f);
  EXPECT_FLOAT_EQ(p.z, -3.0f);
  EXPECT_FLOAT_EQ(p.vz, -0.3f);
  EXPECT_EQ(p.time_boot_ms, 68u);  // 30 Hz on the 2 ms grid: at 0, 34, 68 ms
  const auto q = b.sink.last<mav::AttitudeQuaternion>();
  EXPECT_FLOAT_EQ(q.q4, static_cast<float>(std::sin(0.25)));
  EXPECT_FLOAT_EQ(q.yawspeed, 0.03f);
  const auto o = b.sink.last<mav::Odometry>();
  EXPECT_EQ(o.frame_id, px4::kFrameLocalNed);
  EXPECT_EQ(o.child_frame_id, px4::kFrameBodyFrd);
  EXPECT_FLOAT_EQ(o.vx, 0.4f);
  EXPECT_FLOAT_EQ(o.y, -2.0f);
  EXPECT_TRUE(std::isnan(o.pose_covariance[0]));
  const auto imu = b.sink.last<mav::HighresImu>();
  EXPECT_FLOAT_EQ(imu.zacc, -9.81f);
  EXPECT_EQ(imu.fields_updated, 0x3F);
}

TEST(Px4Behavior, MocapOdometryIsCountedInPx4Frames) {
  Bench b;
  mav::Odometry o;
  o.x = 1.0f;
  o.y = 2.0f;
  o.z = -0.5f;
  o.frame_id = px4::kFrameLocalNed;
  o.child_frame_id = px4::kFrameBodyFrd;
  o.estimator_type = px4::kEstimatorMocap;
  b.deliver(o, 0);
  b.deliver(o, 10 * kMs);
  o.child_frame_id = 21;  // LOCAL_FLU: not taken
  b.deliver(o, 20 * kMs);
  EXPECT_EQ(b.behavior.counters().odometry, 2u);
  EXPECT_EQ(b.behavior.counters().odometry_refused, 1u);
  ASSERT_TRUE(b.behavior.mocap_position());
  EXPECT_EQ(*b.behavior.mocap_position(), Eigen::Vector3d(1.0, 2.0, -0.5));
}

TEST(Px4Behavior, BatteryDrainsWhileFlying) {
  Bench b;
  take_off(b);
  const double before = b.behavior.battery_remaining();
  b.run(3000 * kMs, 13'000 * kMs, 20 * kMs);
  EXPECT_LT(b.behavior.battery_remaining(), before);
  const mav::BatteryStatus battery = b.sink.last<mav::BatteryStatus>();
  EXPECT_GT(battery.current_battery, 100);  // > 1 A in the air
  EXPECT_LT(battery.voltages[0], 4200);
  EXPECT_GT(battery.voltages[0], 3500);
  EXPECT_EQ(battery.voltages[4], 0xFFFF);
  EXPECT_NEAR(b.sink.last<mav::SysStatus>().voltage_battery, 4 * battery.voltages[0], 4);  // rounding per cell
}

}  // namespace
}  // namespace osprey::px4_emulator
