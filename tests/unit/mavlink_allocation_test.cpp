// Nothing on the MAVLink hot path allocates: encoding, parsing (signing and checking signatures
// too) and the UDP transport's reads and writes.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "../support/mavlink_samples.hpp"
#include "allocation_counter.hpp"
#include "osprey/mavlink/encoder.hpp"
#include "osprey/mavlink/parser.hpp"
#include "osprey/transport/udp.hpp"

namespace mav = osprey::mavlink;
using osprey::test::allocation_count;

TEST(MavlinkAllocation, EncodeAndParseAllocateNothing) {
  for (bool sign : {false, true}) {
    SCOPED_TRACE(sign ? "signed" : "unsigned");
    const auto key = mav::SigningKey::from_passphrase("k");
    mav::Encoder encoder(1, 1);
    mav::ParserConfig config;
    if (sign) {
      encoder.enable_signing(key, 1);
      config.signing_key = key;
    }
    mav::Parser parser(config);
    std::array<std::uint8_t, mav::kMaxFrameLength> out{};
    std::size_t frames = 0;
    const auto round = [&] {
      mav::for_each_message_type([&]<class M>() {
        std::span<const std::uint8_t> in(out.data(), encoder.encode(osprey::test::mavlink_sample<M>(1), out));
        while (const mav::Frame* f = parser.next(in)) frames += mav::decode<M>(*f).has_value() ? 1 : 0;
      });
    };
    round();  // warm-up
    const long before = allocation_count();
    for (int i = 0; i < 100; ++i) round();
    EXPECT_EQ(allocation_count() - before, 0);
    EXPECT_EQ(frames, 16u * 101);
  }
}

TEST(MavlinkAllocation, UdpReadsAndWritesAllocateNothing) {
  osprey::transport::UdpTransport a("udp://127.0.0.1:0");
  osprey::transport::UdpTransport b("udp://127.0.0.1:0?remote=127.0.0.1:" + std::to_string(a.local_port()));
  std::array<std::uint8_t, 64> frame{};
  frame.fill(0xAB);
  std::array<std::uint8_t, 512> buffer{};
  const long before = allocation_count();
  std::size_t got = 0;
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(b.write(frame));
    while (a.wait_readable(std::chrono::milliseconds(1000)) && (got += a.read(buffer)) % 64 != 0) {}
  }
  EXPECT_EQ(allocation_count() - before, 0);
  EXPECT_EQ(got, 6400u);
}
