// The px4 driver's protocol allocates nothing in steady state (osprey/mavlink/px4_link.hpp): a
// step's poll (telemetry, ACKs, TIMESYNC replies), setpoint and mocap sending, and the periodic
// part (heartbeat, TIMESYNC, commands), over UDP on 127.0.0.1 against a raw autopilot socket.
#include <gtest/gtest.h>

#include <array>

#include "allocation_counter.hpp"
#include "osprey/mavlink/encoder.hpp"
#include "osprey/mavlink/parser.hpp"
#include "osprey/mavlink/px4_link.hpp"
#include "osprey/transport/udp.hpp"

namespace mav = osprey::mavlink;
namespace px4 = osprey::mavlink::px4;
using osprey::test::allocation_count;

TEST(Px4LinkAllocation, SteadyStateStepsAllocateNothing) {
  osprey::transport::UdpTransport autopilot("udp://127.0.0.1:0");
  osprey::transport::UdpTransport driver("udp://127.0.0.1:0?remote=127.0.0.1:" +
                                         std::to_string(autopilot.local_port()));
  px4::LinkConfig config;
  config.message_rates.clear();
  px4::Link link(driver, config);
  mav::Encoder encoder(1, 1);
  mav::Parser parser;
  std::array<std::uint8_t, mav::kMaxFrameLength> out{};
  std::array<std::uint8_t, 2048> in{};
  osprey::msg::VehicleAttitudeSetpoint sp;
  sp.thrust = 0.5;
  osprey::msg::Pose pose;
  osprey::msg::Imu imu;
  const auto send = [&](const auto& m) { autopilot.write({out.data(), encoder.encode(m, out)}); };
  int acks = 0;
  // One step of both ends at `t`: the autopilot answers what came (TIMESYNC, commands) and streams.
  const auto step = [&](osprey::Time t) {
    while (const std::size_t n = autopilot.read(in)) {
      std::span<const std::uint8_t> rest(in.data(), n);
      while (const mav::Frame* f = parser.next(rest)) {
        if (auto ts = mav::decode<mav::Timesync>(*f); ts && ts->tc1 == 0) {
          mav::Timesync reply;
          reply.tc1 = t + 5;
          reply.ts1 = ts->ts1;
          send(reply);
        }
        if (auto c = mav::decode<mav::CommandLong>(*f)) {
          mav::CommandAck ack;
          ack.command = c->command;
          send(ack);
          ++acks;
        }
      }
    }
    mav::Heartbeat hb;
    hb.type = px4::kTypeQuadrotor;
    hb.autopilot = px4::kAutopilotPx4;
    if (t % osprey::kNanosecondsPerSecond == 0) send(hb);
    mav::HighresImu m;
    m.time_usec = static_cast<std::uint64_t>(t / 1000);
    send(m);
    link.poll(t);
    link.send_setpoint(sp, t);
    pose.stamp = t;
    link.send_mocap(pose, t);
    link.update(t);
    link.take_imu(imu);
  };
  osprey::Time t = 0;
  for (; t < 3 * osprey::kNanosecondsPerSecond; t += 4'000'000) step(t);  // warm-up: connect, sync
  ASSERT_TRUE(link.connected());
  ASSERT_TRUE(link.clock_synced());
  const long before = allocation_count();
  for (int i = 0; i < 1000; ++i, t += 4'000'000) {
    step(t);
    if (i == 500) link.arm(t);  // a command, its ACK
  }
  EXPECT_EQ(allocation_count() - before, 0);
  EXPECT_TRUE(link.connected());
  EXPECT_GE(acks, 1);
  EXPECT_GT(link.stats().setpoints_sent, 1000u);
}
