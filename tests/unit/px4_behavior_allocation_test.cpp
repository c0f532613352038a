// The PX4 emulator's behaviour does not allocate in its steady state (every malloc counted): a
// flight in offboard with setpoints, TIMESYNC and mocap ODOMETRY coming in, every telemetry stream
// going out, mode and arm commands, and the offboard-loss failsafe with its STATUSTEXT.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "allocation_counter.hpp"
#include "osprey/mavlink/encoder.hpp"
#include "osprey/mavlink/parser.hpp"
#include "osprey/mavlink/px4.hpp"
#include "px4_behavior.hpp"

namespace osprey::px4_emulator {
namespace {

namespace mav = osprey::mavlink;
namespace px4 = osprey::mavlink::px4;

class CountingSink final : public FrameSink {
 public:
  void send(std::span<const std::uint8_t> frame) override {
    bytes += frame.size();
    ++frames;
  }
  std::size_t bytes = 0, frames = 0;
};

/// A frame of `m` from the companion, parsed once (outside the counted part).
template <class M>
mav::Frame frame_of(const M& m) {
  mav::Encoder encoder(255, 190);
  std::array<std::uint8_t, mav::kMaxFrameLength> buffer{};
  const std::size_t n = encoder.encode(m, buffer);
  mav::Parser parser;
  std::span<const std::uint8_t> in(buffer.data(), n);
  const mav::Frame* f = parser.next(in);
  EXPECT_NE(f, nullptr);
  return *f;
}

TEST(Px4BehaviorAllocation, SteadyFlightCommandsAndFailsafeDoNotAllocate) {
  CountingSink sink;
  Px4Behavior b(Px4Config{}, PositionControl(1.5, 9.81, multibody::ThrustCurve(0.3, 40.0)), sink);
  mav::SetAttitudeTarget s;
  s.thrust = 0.5f;
  s.target_system = 1;
  s.target_component = 1;
  s.type_mask = px4::kIgnoreBodyRollRate | px4::kIgnoreBodyPitchRate | px4::kIgnoreBodyYawRate;
  const mav::Frame setpoint = frame_of(s);
  const mav::Frame timesync = frame_of(mav::Timesync{0, 12345, 1, 1});
  mav::Odometry o;
  o.frame_id = px4::kFrameLocalNed;
  o.child_frame_id = px4::kFrameBodyFrd;
  const mav::Frame odometry = frame_of(o);
  mav::CommandLong c;
  c.target_system = 1;
  c.target_component = 1;
  c.command = px4::kCmdDoSetMode;
  c.param1 = 1;
  c.param2 = 6;
  const mav::Frame offboard = frame_of(c);
  c.command = px4::kCmdComponentArmDisarm;
  c.param1 = 1;
  c.param2 = 0;
  const mav::Frame arm = frame_of(c);
  c.command = px4::kCmdSetMessageInterval;
  c.param1 = 31;
  c.param2 = 5000;
  const mav::Frame interval = frame_of(c);

  VehicleEstimate e;
  constexpr std::int64_t kStep = 2'000'000;
  const long before = ::osprey::test::allocation_count();
  for (std::int64_t k = 0; k < 5000; ++k) {  // 10 s at 500 Hz
    const std::int64_t t = k * kStep;
    if (k < 3000 && k % 10 == 0) b.handle(setpoint, t);  // setpoints for 6 s, then the loss
    if (k % 50 == 0) b.handle(timesync, t);
    if (k % 4 == 0) b.handle(odometry, t);
    if (k == 700) b.handle(offboard, t);
    if (k == 701) b.handle(arm, t);
    if (k == 702) b.handle(interval, t);
    if (k == 800) e.position_ned.z() = -1.0;
    b.update(t, e, 0.002);
    b.setpoint(e, 0.002);
  }
  EXPECT_EQ(::osprey::test::allocation_count() - before, 0) << "allocations in the behaviour's steady state";
  EXPECT_TRUE(b.armed());
  EXPECT_EQ(b.counters().failsafes, 1u);
  EXPECT_EQ(b.custom_mode(), px4::custom_mode(px4::MainMode::Auto, px4::AutoSubMode::Loiter));
  EXPECT_GT(sink.frames, 2500u);  // the streams, ATTITUDE_QUATERNION at 200 Hz from 1.4 s on
}

}  // namespace
}  // namespace osprey::px4_emulator
