// The px4 driver's protocol (osprey/mavlink/px4_link.hpp) against a scripted autopilot
// (tests/support/scripted_autopilot.hpp) over in-memory datagrams, with time driven explicitly:
// heartbeats, link loss, message rates, the offboard engagement with its ACKs, retries and
// refusals, TIMESYNC, and the frames of the setpoints and the mocap odometry.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "../support/scripted_autopilot.hpp"
#include "osprey/geometry/lie.hpp"
#include "osprey/geometry/px4_frames.hpp"
#include "osprey/mavlink/px4_link.hpp"
#include "osprey/transport/udp.hpp"

namespace mav = osprey::mavlink;
namespace px4 = osprey::mavlink::px4;
using osprey::Time;
using osprey::msg::VehicleStatus;
using osprey::testing::MemoryLink;
using osprey::testing::ScriptedAutopilot;

namespace {

constexpr Time kMs = 1'000'000;
constexpr Time kS = osprey::kNanosecondsPerSecond;

struct Events final : px4::LinkEventSink {
  std::vector<px4::LinkEvent::Kind> kinds;
  std::vector<int> states;
  std::vector<px4::CommandOutcome> outcomes;
  std::vector<Time> lost_at;
  Time now = 0;
  void on_event(const px4::LinkEvent& e) override {
    kinds.push_back(e.kind);
    if (e.kind == px4::LinkEvent::Kind::StateChanged) states.push_back(e.engage_state);
    if (e.kind == px4::LinkEvent::Kind::CommandRefused || e.kind == px4::LinkEvent::Kind::CommandTimedOut)
      outcomes.push_back(*e.command);
    if (e.kind == px4::LinkEvent::Kind::LinkLost) lost_at.push_back(now);
  }
};

osprey::msg::VehicleAttitudeSetpoint hover() {
  osprey::msg::VehicleAttitudeSetpoint sp;
  sp.thrust = 0.5;
  return sp;
}

/// The driver's link and a scripted autopilot, stepped together every `dt`.
struct Bench {
  MemoryLink wire;
  ScriptedAutopilot autopilot{wire.autopilot};
  Events events;
  px4::Link link;
  Time now = 0;
  Time dt = kMs;
  Time setpoint_period = 0;  ///< 0: no setpoints
  Time next_setpoint = 0;

  explicit Bench(px4::LinkConfig config = {}) : link(wire.driver, std::move(config), &events) {}

  /// Runs until `until` (exclusive) or `stop` holds; returns whether `stop` held.
  bool run(Time until, const std::function<bool()>& stop = {}) {
    for (; now < until; now += dt) {
      events.now = now;
      autopilot.serve(now);
      link.poll(now);
      if (setpoint_period > 0 && now >= next_setpoint) {
        link.send_setpoint(hover(), now);
        next_setpoint = now + setpoint_period;
      }
      link.update(now);
      if (stop && stop()) return true;
    }
    return false;
  }
};

std::vector<std::uint16_t> commands_of(const ScriptedAutopilot& ap, std::uint16_t only = 0) {
  std::vector<std::uint16_t> out;
  for (const auto& c : ap.all<mav::CommandLong>())
    if (only == 0 || c.command == only) out.push_back(c.command);
  return out;
}

TEST(Px4Link, SendsTheCompanionHeartbeatAt1HzAndAdoptsTheAutopilot) {
  Bench b;
  b.run(5 * kS);
  const auto hbs = b.autopilot.all<mav::Heartbeat>();
  ASSERT_EQ(hbs.size(), 5u);
  for (const auto& hb : hbs) {
    EXPECT_EQ(hb.type, px4::kTypeOnboardController);
    EXPECT_EQ(hb.autopilot, px4::kAutopilotInvalid);
  }
  const auto times = b.autopilot.times<mav::Heartbeat>();
  for (std::size_t i = 1; i < times.size(); ++i) EXPECT_EQ(times[i] - times[i - 1], kS);
  for (const auto& r : b.autopilot.received) {
    EXPECT_EQ(r.frame.system_id, 1);
    EXPECT_EQ(r.frame.component_id, 191);
  }
  EXPECT_TRUE(b.link.connected());
  EXPECT_EQ(b.link.identity().system_id, 1);
  EXPECT_EQ(b.link.identity().autopilot, px4::kAutopilotPx4);
  EXPECT_FALSE(b.link.armed());
}

TEST(Px4Link, AsksForTheTelemetryRatesOnConnectingEachAcknowledged) {
  Bench b;
  b.run(2 * kS);
  const auto cmds = b.autopilot.all<mav::CommandLong>();
  const auto rates = px4::default_message_rates();
  ASSERT_EQ(cmds.size(), rates.size());
  for (std::size_t i = 0; i < rates.size(); ++i) {
    EXPECT_EQ(cmds[i].command, px4::kCmdSetMessageInterval);
    EXPECT_EQ(cmds[i].param1, static_cast<float>(rates[i].message_id));
    EXPECT_FLOAT_EQ(cmds[i].param2, static_cast<float>(1e6 / rates[i].rate_hz));
    EXPECT_EQ(cmds[i].target_system, 1);
    EXPECT_EQ(cmds[i].target_component, 1);
    EXPECT_EQ(cmds[i].confirmation, 0);
  }
  EXPECT_EQ(b.link.stats().commands_accepted, rates.size());
  EXPECT_FALSE(b.link.command_pending());
}

TEST(Px4Link, ReportsALinkLossWithinTheHeartbeatTimeoutAndRecovers) {
  Bench b;
  b.run(2 * kS);
  ASSERT_TRUE(b.link.connected());
  b.autopilot.heartbeats = false;  // from t = 2 s on: its last HEARTBEAT left before
  b.run(5 * kS);
  EXPECT_FALSE(b.link.connected());
  ASSERT_EQ(b.events.lost_at.size(), 1u);
  // Lost 1.5 s after the last HEARTBEAT (at most 2 s), reported on the first step past it.
  EXPECT_GE(b.events.lost_at[0], 1 * kS + 3 * kS / 2);
  EXPECT_LE(b.events.lost_at[0], 2 * kS + 3 * kS / 2 + b.dt);
  EXPECT_EQ(b.link.stats().link_losses, 1u);
  {
    VehicleStatus s;
    b.link.status(s, b.now);
    EXPECT_FALSE(s.connected);
    EXPECT_EQ(s.link_losses, 1);
    EXPECT_GT(s.heartbeat_age_s, 1.5);
  }
  const std::size_t before = commands_of(b.autopilot, px4::kCmdSetMessageInterval).size();
  b.autopilot.heartbeats = true;
  b.run(7 * kS);
  EXPECT_TRUE(b.link.connected());
  EXPECT_EQ(commands_of(b.autopilot, px4::kCmdSetMessageInterval).size(), 2 * before);  // asked again
}

TEST(Px4Link, EngagesOffboardOnlyAfterTheStreamThenArms) {
  Bench b;
  b.setpoint_period = 20 * kMs;  // 50 Hz
  b.next_setpoint = 500 * kMs;
  b.link.request_engage(0);
  EXPECT_EQ(b.link.engage_state(), VehicleStatus::kStreaming);
  ASSERT_TRUE(b.run(10 * kS, [&] { return b.link.engage_state() == VehicleStatus::kEngaged; }));
  const auto sp_times = b.autopilot.times<mav::SetAttitudeTarget>();
  ASSERT_FALSE(sp_times.empty());
  Time mode_at = -1, arm_at = -1;
  for (const auto& r : b.autopilot.received)
    if (auto c = mav::decode<mav::CommandLong>(r.frame)) {
      if (c->command == px4::kCmdDoSetMode && mode_at < 0) {
        mode_at = r.at;
        EXPECT_EQ(c->param1, px4::kModeFlagCustomModeEnabled);
        EXPECT_EQ(c->param2, 6.0f);
      }
      if (c->command == px4::kCmdComponentArmDisarm && arm_at < 0) {
        arm_at = r.at;
        EXPECT_EQ(c->param1, 1.0f);
      }
    }
  ASSERT_GE(mode_at, 0);
  ASSERT_GE(arm_at, 0);
  EXPECT_GT(mode_at - sp_times.front(), kS);  // streamed for more than 1 s first
  EXPECT_GT(arm_at, mode_at);                 // arming after OFFBOARD was accepted and shown
  EXPECT_TRUE(b.link.armed());
  EXPECT_TRUE(b.link.offboard());
  const std::vector<int> expected{VehicleStatus::kStreaming, VehicleStatus::kSettingMode, VehicleStatus::kArming,
                                  VehicleStatus::kEngaged};
  EXPECT_EQ(b.events.states, expected);

  // A pilot switching to POSCTL disengages, and nothing re-engages by itself.
  b.autopilot.custom_mode = px4::custom_mode(px4::MainMode::Posctl);
  const Time t = b.now;
  ASSERT_TRUE(b.run(t + 3 * kS, [&] { return b.link.engage_state() == VehicleStatus::kDisengaged; }));
  b.run(b.now + 3 * kS);
  EXPECT_EQ(b.link.engage_state(), VehicleStatus::kDisengaged);
  EXPECT_EQ(commands_of(b.autopilot, px4::kCmdDoSetMode).size(), 1u);
}

TEST(Px4Link, DoesNotEngageOnASetpointStreamSlowerThan2Hz) {
  Bench b;
  b.setpoint_period = 600 * kMs;
  b.link.request_engage(0);
  b.run(8 * kS);
  EXPECT_EQ(b.link.engage_state(), VehicleStatus::kStreaming);
  EXPECT_TRUE(commands_of(b.autopilot, px4::kCmdDoSetMode).empty());
  EXPECT_GT(b.link.stats().setpoints_sent, 10u);
}

TEST(Px4Link, ARefusedArmIsReportedWithPx4sResultAndItsStatustext) {
  for (const bool text_first : {true, false}) {
    Bench b;
    b.autopilot.reply_delay = 5 * kMs;
    b.autopilot.scripts[px4::kCmdComponentArmDisarm] = {0, static_cast<std::uint8_t>(px4::Result::Denied),
                                                        "Arming denied: Resolve system health failures first",
                                                        text_first};
    b.setpoint_period = 10 * kMs;
    b.link.request_engage(0);
    ASSERT_TRUE(b.run(10 * kS, [&] { return !b.events.outcomes.empty(); })) << text_first;
    EXPECT_EQ(b.link.engage_state(), VehicleStatus::kFailed);
    const px4::CommandOutcome& o = b.events.outcomes.front();
    EXPECT_EQ(o.command, px4::kCmdComponentArmDisarm);
    EXPECT_EQ(o.result, static_cast<int>(px4::Result::Denied));
    EXPECT_EQ(o.text_view(), std::string("Arming denied: Resolve system health failures first").substr(0, 50))
        << text_first;  // STATUSTEXT holds 50 characters
    EXPECT_EQ(b.link.stats().commands_refused, 1u);
    EXPECT_EQ(commands_of(b.autopilot, px4::kCmdComponentArmDisarm).size(), 1u);  // a refusal is not retried
    VehicleStatus s;
    b.link.status(s, b.now);
    EXPECT_EQ(s.last_command, px4::kCmdComponentArmDisarm);
    EXPECT_EQ(s.last_result, 2);
    EXPECT_EQ(s.commands_refused, 1);
  }
}

TEST(Px4Link, AnUnansweredCommandIsResentThenReportedAsTimedOut) {
  px4::LinkConfig config;
  config.message_rates.clear();
  Bench b(config);
  b.autopilot.scripts[px4::kCmdDoSetMode] = {100, 0, "", false};  // never answers
  b.setpoint_period = 10 * kMs;
  b.link.request_engage(0);
  ASSERT_TRUE(b.run(10 * kS, [&] { return b.link.engage_state() == VehicleStatus::kFailed; }));
  const auto cmds = b.autopilot.all<mav::CommandLong>();
  ASSERT_EQ(cmds.size(), 4u);  // 1 + 3 retries
  for (std::size_t i = 0; i < cmds.size(); ++i) EXPECT_EQ(cmds[i].confirmation, i);
  const auto times = b.autopilot.times<mav::CommandLong>();
  EXPECT_EQ(times.back() - times.front(), 3 * 500 * kMs);
  // Failed 0.5 s after the last attempt, not later.
  EXPECT_LE(b.now - times.back(), 500 * kMs + 2 * b.dt);
  ASSERT_EQ(b.events.outcomes.size(), 1u);
  EXPECT_EQ(b.events.outcomes[0].result, VehicleStatus::kResultTimeout);
  EXPECT_EQ(b.events.outcomes[0].attempts, 4);
  EXPECT_EQ(b.link.stats().commands_timed_out, 1u);
}

TEST(Px4Link, TimesyncEstimatesTheOffsetWithinHalfTheShortestRoundTrip) {
  Bench b;
  b.autopilot.clock_offset_ns = 12'345'678'901;
  b.autopilot.reply_delay = 20 * kMs;
  b.run(3 * kS);
  ASSERT_TRUE(b.link.clock_synced());
  EXPECT_NEAR(static_cast<double>(b.link.clock_offset_ns()), 12'345'678'901.0, static_cast<double>(b.dt));
  EXPECT_GE(b.link.stats().timesync_samples, 4u);
  // An IMU sample taken at autopilot time T arrives stamped with osprey's time of T.
  mav::HighresImu imu;
  const Time sample_osprey = b.now - 3 * kMs;
  imu.time_usec = static_cast<std::uint64_t>((sample_osprey + b.autopilot.clock_offset_ns) / 1000);
  imu.zacc = -9.81f;
  imu.xgyro = 0.1f;
  imu.ygyro = 0.2f;
  b.autopilot.send_now(imu);
  b.run(b.now + 2 * b.dt);
  osprey::msg::Imu out;
  ASSERT_TRUE(b.link.take_imu(out));
  EXPECT_NEAR(static_cast<double>(out.stamp), static_cast<double>(sample_osprey), 2.0 * static_cast<double>(b.dt));
  EXPECT_NEAR(out.linear_acceleration.z(), 9.81, 1e-5);  // FRD -> FLU: specific force up at rest
  EXPECT_NEAR(out.angular_velocity.x(), 0.1, 1e-6);
  EXPECT_NEAR(out.angular_velocity.y(), -0.2, 1e-6);
  EXPECT_FALSE(b.link.take_imu(out));  // taken once
}

// Over a real UDP socket on 127.0.0.1: the autopilot answers at once, the link reads the reply
// only 8 ms later (its owner polls once a step). Timed by the read, every round trip would be
// 8 ms and the offset 4 ms off; timed by the datagram's kernel receive stamp, it is not.
TEST(Px4Link, OverUdpATimesyncReplyReadLateIsTimedByItsArrival) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const auto clock = [&] {
    return static_cast<Time>(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count());
  };
  constexpr Time kOffset = 7 * kS + 123 * kMs;  // the autopilot's clock - ours
  osprey::transport::UdpTransport autopilot("udp://127.0.0.1:0");
  osprey::transport::UdpTransport driver("udp://127.0.0.1:0?remote=127.0.0.1:" +
                                         std::to_string(autopilot.local_port()));
  px4::LinkConfig config;
  config.message_rates.clear();
  config.timesync_period = 200 * kMs;  // 20 ms until 4 samples
  px4::Link link(driver, config);
  mav::Encoder encoder(1, 1);
  mav::Parser parser;
  std::array<std::uint8_t, 2048> in{};
  std::array<std::uint8_t, mav::kMaxFrameLength> out{};
  const auto send = [&](const auto& m) {
    autopilot.write({out.data(), encoder.encode(m, std::span<std::uint8_t>(out))});
  };
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  while (link.stats().timesync_samples < 6 && Clock::now() < deadline) {
    link.update(clock());  // our HEARTBEAT, then a TIMESYNC request when due
    // The autopilot: a HEARTBEAT, and each request answered the moment it is read.
    if (autopilot.wait_readable(std::chrono::milliseconds(2)))
      while (const std::size_t n = autopilot.read(in)) {
        std::span<const std::uint8_t> rest(in.data(), n);
        while (const mav::Frame* f = parser.next(rest))
          if (const auto ts = mav::decode<mav::Timesync>(*f); ts && ts->tc1 == 0) {
            mav::Timesync reply;
            reply.tc1 = clock() + kOffset;
            reply.ts1 = ts->ts1;
            reply.target_system = 1;
            reply.target_component = 191;
            send(reply);
          }
        while (parser.finish()) {}
      }
    mav::Heartbeat hb;
    hb.type = px4::kTypeQuadrotor;
    hb.autopilot = px4::kAutopilotPx4;
    send(hb);
    std::this_thread::sleep_for(std::chrono::milliseconds(8));  // the owner's late step: what is tested
    link.poll(clock());
  }
  ASSERT_TRUE(link.clock_synced());
  ASSERT_GE(link.stats().timesync_samples, 6u);
  EXPECT_LT(link.clock_offset_rtt_ns(), 4 * kMs) << "the round trip includes the late read";
  EXPECT_NEAR(static_cast<double>(link.clock_offset_ns()), static_cast<double>(kOffset), 1e6);
}

TEST(Px4Link, TimesyncDiscardsSlowRoundTripsAndAnswersTheAutopilot) {
  Bench b;
  b.autopilot.reply_delay = 300 * kMs;  // beyond timesync_max_rtt (0.2 s)
  b.run(3 * kS);
  EXPECT_FALSE(b.link.clock_synced());
  EXPECT_GT(b.link.stats().timesync_discarded, 0u);
  // The autopilot's own request is answered with our clock.
  mav::Timesync req;
  req.tc1 = 0;
  req.ts1 = 777;
  b.autopilot.send_now(req);
  b.run(b.now + 2 * b.dt);
  bool answered = false;
  for (const auto& ts : b.autopilot.all<mav::Timesync>())
    if (ts.ts1 == 777 && ts.tc1 > 0) answered = true;
  EXPECT_TRUE(answered);
}

TEST(Px4Link, SetpointsInPx4FramesAndInvalidOnesNotSent) {
  Bench b;
  b.run(1 * kS);
  osprey::msg::VehicleAttitudeSetpoint sp;
  // osprey yaw 0 faces East; PX4's yaw is then +90 deg about NED down.
  sp.orientation = Eigen::Vector4d(1, 0, 0, 0);
  sp.body_rates = Eigen::Vector3d(0.1, 0.2, 0.3);
  sp.thrust = 1.5;  // clamped
  ASSERT_TRUE(b.link.send_setpoint(sp, b.now));
  b.run(b.now + 2 * b.dt);
  auto sent = b.autopilot.all<mav::SetAttitudeTarget>();
  ASSERT_EQ(sent.size(), 1u);
  const auto& m = sent[0];
  const Eigen::Vector4d q = osprey::geometry::px4::ned_frd_quaternion_from_enu_flu(sp.orientation);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(m.q[static_cast<std::size_t>(i)], q(i), 1e-6);
  const double yaw = osprey::geometry::yaw_from_wxyz(Eigen::Vector4d(m.q[0], m.q[1], m.q[2], m.q[3]));
  EXPECT_NEAR(std::abs(yaw), M_PI / 2, 1e-6);
  EXPECT_FLOAT_EQ(m.body_roll_rate, 0.1f);
  EXPECT_FLOAT_EQ(m.body_pitch_rate, -0.2f);
  EXPECT_FLOAT_EQ(m.body_yaw_rate, -0.3f);
  EXPECT_FLOAT_EQ(m.thrust, 1.0f);
  EXPECT_EQ(m.type_mask, 0);
  EXPECT_EQ(m.target_system, 1);

  sp.orientation.setZero();
  EXPECT_FALSE(b.link.send_setpoint(sp, b.now));
  sp.orientation = Eigen::Vector4d(1, 0, 0, 0);
  sp.thrust = std::nan("");
  EXPECT_FALSE(b.link.send_setpoint(sp, b.now));
  b.run(b.now + 2 * b.dt);
  EXPECT_EQ(b.autopilot.all<mav::SetAttitudeTarget>().size(), 1u);
  EXPECT_EQ(b.link.stats().setpoints_invalid, 2u);
}

TEST(Px4Link, MocapGoesOutAsOdometryFromAMocapEstimator) {
  Bench b;
  b.run(1 * kS);
  osprey::msg::Pose pose;
  pose.stamp = 987'654'321;
  pose.position = Eigen::Vector3d(1, 2, 3);
  ASSERT_TRUE(b.link.send_mocap(pose, b.now));
  b.run(b.now + 2 * b.dt);
  const auto odo = b.autopilot.all<mav::Odometry>();
  ASSERT_EQ(odo.size(), 1u);
  EXPECT_EQ(odo[0].time_usec, 987'654u);
  EXPECT_FLOAT_EQ(odo[0].x, 2.0f);  // North = osprey y
  EXPECT_FLOAT_EQ(odo[0].y, 1.0f);  // East = osprey x
  EXPECT_FLOAT_EQ(odo[0].z, -3.0f);
  EXPECT_EQ(odo[0].frame_id, px4::kFrameLocalNed);
  EXPECT_EQ(odo[0].child_frame_id, px4::kFrameBodyFrd);
  EXPECT_EQ(odo[0].estimator_type, px4::kEstimatorMocap);
  EXPECT_TRUE(std::isnan(odo[0].vx));
  EXPECT_TRUE(std::isnan(odo[0].velocity_covariance[0]));
  EXPECT_FLOAT_EQ(odo[0].pose_covariance[0], 0.005f * 0.005f);
}

TEST(Px4Link, DisarmAndLandAreCommandsThatEndTheEngagement) {
  Bench b;
  b.setpoint_period = 10 * kMs;
  b.link.request_engage(0);
  ASSERT_TRUE(b.run(10 * kS, [&] { return b.link.engage_state() == VehicleStatus::kEngaged; }));
  b.link.land(b.now);
  EXPECT_EQ(b.link.engage_state(), VehicleStatus::kIdle);
  ASSERT_TRUE(b.run(b.now + 3 * kS,
                    [&] { return px4::sub_mode(b.link.autopilot_heartbeat().custom_mode) == px4::AutoSubMode::Land; }));
  b.link.disarm(b.now);
  ASSERT_TRUE(b.run(b.now + 3 * kS, [&] { return !b.link.armed(); }));
  EXPECT_EQ(commands_of(b.autopilot, px4::kCmdNavLand).size(), 1u);
  EXPECT_EQ(commands_of(b.autopilot, px4::kCmdComponentArmDisarm).size(), 2u);  // arm, disarm
}

TEST(Px4Link, WithASigningKeyUnsignedFramesAreRefused) {
  px4::LinkConfig config;
  config.signing_key = mav::SigningKey::from_passphrase("osprey test");
  Bench b(config);
  b.run(3 * kS);
  EXPECT_FALSE(b.link.connected());  // the scripted autopilot does not sign
  EXPECT_GT(b.link.parser().stats().unsigned_refused, 0u);
  for (const auto& r : b.autopilot.received) EXPECT_TRUE(r.frame.is_signed);
}

}  // namespace
