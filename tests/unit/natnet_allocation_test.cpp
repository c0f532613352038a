// Nothing on the NatNet driver's hot path allocates: parsing a 4.1 frame with rigid bodies and the
// sections it skips, converting its bodies to osprey's axes, and encoding a keep-alive.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "allocation_counter.hpp"
#include "osprey/natnet/protocol.hpp"
#include "osprey/natnet/up_axis.hpp"

namespace nn = osprey::natnet;
using osprey::test::allocation_count;

TEST(NatNetAllocation, ParsingFramesAllocatesNothing) {
  nn::Frame f;
  f.rigid_bodies_kept = 3;
  for (std::size_t i = 0; i < 3; ++i) {
    f.rigid_bodies[i].id = static_cast<std::int32_t>(i + 1);
    f.rigid_bodies[i].orientation = {0, 0, 0, 1};
    f.rigid_bodies[i].params = 1;
  }
  std::vector<std::uint8_t> bytes(nn::kMaxPacketSize);
  bytes.resize(nn::encode_frame(bytes, f, nn::Version{4, 1, 0, 0}, {10, 5, 20}));
  nn::Parser parser;
  parser.set_version(nn::Version{4, 1, 0, 0});
  std::array<std::uint8_t, 16> keep_alive{};
  double sum = 0;
  ASSERT_EQ(parser.parse(bytes), nn::Kind::Frame);
  const long before = allocation_count();
  for (int i = 0; i < 500; ++i) {
    if (parser.parse(bytes) != nn::Kind::Frame) break;
    for (const nn::RigidBody& b : parser.frame().bodies()) sum += nn::to_world(nn::UpAxis::Y, b).orientation[0];
    (void)nn::encode_keep_alive(keep_alive);
  }
  EXPECT_EQ(allocation_count() - before, 0);
  EXPECT_EQ(parser.stats().frames, 501u);
  EXPECT_DOUBLE_EQ(sum, 1500.0);
}
