// The MAVLink codec without I/O: CRC, the message table against the common dialect's figures,
// golden frames, truncation, and every message through encode and parse (v2, signed, v1).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "../support/mavlink_samples.hpp"
#include "../support/paths.hpp"
#include "osprey/check.hpp"
#include "osprey/mavlink/crc.hpp"
#include "osprey/mavlink/encoder.hpp"
#include "osprey/mavlink/parser.hpp"
#include "osprey/mavlink/px4.hpp"
#include "osprey/value.hpp"

namespace mav = osprey::mavlink;
using osprey::test::hex;
using osprey::test::mavlink_payload;
using osprey::test::mavlink_sample;

namespace {

/// Parses `bytes` whole; copies of the frames.
std::vector<mav::Frame> parse_all(mav::Parser& parser, std::span<const std::uint8_t> bytes) {
  std::vector<mav::Frame> out;
  while (const mav::Frame* f = parser.next(bytes)) out.push_back(*f);
  return out;
}

}  // namespace

TEST(MavlinkCrc, CheckValueOfMcrf4xx) {
  const std::string text = "123456789";
  EXPECT_EQ(mav::crc_accumulate(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()), 0x6F91);
}

TEST(MavlinkMessages, TableMatchesTheCommonDialect) {
  // id, CRC_EXTRA, base length, length with extensions: mavlink-mappings 1.0.21-20250824-1.
  struct Row {
    std::string_view name;
    std::uint32_t id;
    int extra, base, max;
  };
  const std::vector<Row> expected = {
      {"HEARTBEAT", 0, 50, 9, 9},
      {"SYS_STATUS", 1, 124, 31, 43},
      {"SET_MODE", 11, 89, 6, 6},
      {"ATTITUDE_QUATERNION", 31, 246, 32, 48},
      {"LOCAL_POSITION_NED", 32, 185, 28, 28},
      {"COMMAND_LONG", 76, 152, 33, 33},
      {"COMMAND_ACK", 77, 143, 3, 10},
      {"SET_ATTITUDE_TARGET", 82, 49, 39, 51},
      {"ATTITUDE_TARGET", 83, 22, 37, 37},
      {"HIGHRES_IMU", 105, 93, 62, 63},
      {"TIMESYNC", 111, 34, 16, 18},
      {"BATTERY_STATUS", 147, 154, 36, 54},
      {"MESSAGE_INTERVAL", 244, 95, 6, 6},
      {"EXTENDED_SYS_STATE", 245, 130, 2, 2},
      {"STATUSTEXT", 253, 83, 51, 54},
      {"ODOMETRY", 331, 91, 230, 233},
  };
  const auto& table = mav::common_messages();
  ASSERT_EQ(table.size(), expected.size());
  for (std::size_t i = 0; i < table.size(); ++i) {
    SCOPED_TRACE(std::string(expected[i].name));
    EXPECT_EQ(table[i].name, expected[i].name);
    EXPECT_EQ(table[i].id, expected[i].id);
    EXPECT_EQ(table[i].crc_extra, expected[i].extra);
    EXPECT_EQ(table[i].base_length, expected[i].base);
    EXPECT_EQ(table[i].max_length, expected[i].max);
    EXPECT_EQ(mav::find_message(table.data(), table.size(), expected[i].id), &table[i]);
  }
  EXPECT_EQ(mav::find_message(table.data(), table.size(), 2), nullptr);
  // Each struct's field list adds up to its length with extensions.
  mav::for_each_message_type([]<class M>() {
    SCOPED_TRACE(std::string(M::kInfo.name));
    EXPECT_EQ(mav::wire::payload_length<M>(), M::kInfo.max_length);
  });
}

TEST(MavlinkEncode, GoldenHeartbeat) {
  mav::Encoder encoder(255, 190);
  mav::Heartbeat hb;
  hb.type = 18;
  hb.autopilot = 8;
  hb.system_status = 4;
  hb.mavlink_version = 3;
  std::array<std::uint8_t, mav::kMaxFrameLength> out{};
  const std::size_t n = encoder.encode(hb, out);
  EXPECT_EQ(hex({out.data(), n}), "fd09000000ffbe000000000000001208000403211a");
  EXPECT_EQ(encoder.next_sequence(), 1);
}

TEST(MavlinkEncode, GoldenSetAttitudeTargetTruncatesTheZeroExtension) {
  mav::Encoder encoder(255, 190);
  encoder.set_next_sequence(1);
  mav::SetAttitudeTarget sp;
  sp.time_boot_ms = 1000;
  sp.q = {1, 0, 0, 0};
  sp.thrust = 0.5f;
  sp.target_system = 1;
  sp.target_component = 1;
  sp.type_mask = 7;
  std::array<std::uint8_t, mav::kMaxFrameLength> out{};
  const std::size_t n = encoder.encode(sp, out);
  EXPECT_EQ(n, 51u);
  EXPECT_EQ(out[1], 39);
  EXPECT_EQ(hex({out.data(), n}),
            "fd27000001ffbe520000e80300000000803f0000000000000000000000000000000000000000000000000000003f0101078bb6");
}

TEST(MavlinkEncode, AllZeroPayloadKeepsItsFirstByte) {
  mav::Encoder encoder(1, 1);
  std::array<std::uint8_t, mav::kMaxFrameLength> out{};
  const std::size_t n = encoder.encode(mav::ExtendedSysState{}, out);
  EXPECT_EQ(out[1], 1);
  EXPECT_EQ(n, mav::kHeaderLengthV2 + 1 + mav::kChecksumLength);
  mav::Parser parser;
  const auto frames = parse_all(parser, {out.data(), n});
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(mav::decode<mav::ExtendedSysState>(frames[0])->landed_state, 0);
}

TEST(MavlinkEncode, EncodeBufferTooSmallIsAnInvariant) {
  mav::Encoder encoder(1, 1);
  std::array<std::uint8_t, 20> small{};
  EXPECT_THROW(encoder.encode(mav::Heartbeat{}, small), osprey::InvariantError);
}

TEST(MavlinkRoundTrip, EveryMessageV2UnsignedSignedAndV1) {
  const auto key = mav::SigningKey::from_passphrase("osprey test key");
  mav::for_each_message_type([&]<class M>() {
    SCOPED_TRACE(std::string(M::kInfo.name));
    const M sample = mavlink_sample<M>(3);
    std::array<std::uint8_t, mav::kMaxFrameLength> out{};
    // v2 unsigned
    mav::Encoder encoder(42, 191);
    std::size_t n = encoder.encode(sample, out);
    mav::Parser parser;
    auto frames = parse_all(parser, {out.data(), n});
    ASSERT_EQ(frames.size(), 1u);
    EXPECT_EQ(frames[0].version, 2);
    EXPECT_EQ(frames[0].system_id, 42);
    EXPECT_EQ(frames[0].component_id, 191);
    EXPECT_EQ(frames[0].message_id, M::kInfo.id);
    EXPECT_FALSE(frames[0].is_signed);
    ASSERT_TRUE(mav::decode<M>(frames[0]).has_value());
    EXPECT_EQ(mavlink_payload(*mav::decode<M>(frames[0])), mavlink_payload(sample));
    EXPECT_EQ(hex(frames[0].bytes()), hex({out.data(), n}));
    // v2 signed, through a parser that requires the key
    encoder.enable_signing(key, 7);
    n = encoder.encode_at(sample, out, 123456789);
    EXPECT_EQ(out[2], mav::kIncompatSigned);
    mav::Parser signed_parser(mav::ParserConfig{.signing_key = key});
    frames = parse_all(signed_parser, {out.data(), n});
    ASSERT_EQ(frames.size(), 1u);
    EXPECT_TRUE(frames[0].is_signed);
    EXPECT_EQ(frames[0].link_id, 7);
    EXPECT_EQ(frames[0].timestamp, 123456789u);
    EXPECT_EQ(mavlink_payload(*mav::decode<M>(frames[0])), mavlink_payload(sample));
    // v1 (ids below 256): the base fields only
    if constexpr (M::kInfo.id < 256) {
      const auto payload = mavlink_payload(sample);
      n = mav::encode_frame_v1(M::kInfo, {9, 42, 191}, payload.data(), out);
      EXPECT_EQ(n, mav::kHeaderLengthV1 + M::kInfo.base_length + mav::kChecksumLength);
      frames = parse_all(parser, {out.data(), n});
      ASSERT_EQ(frames.size(), 1u);
      EXPECT_EQ(frames[0].version, 1);
      EXPECT_EQ(frames[0].sequence, 9);
      EXPECT_EQ(mavlink_payload(*mav::decode<M>(frames[0])), mavlink_payload(osprey::test::without_extensions(sample)));
      EXPECT_EQ(parser.stats().v1_frames, 1u);
    }
    // Another message's frame is not this one.
    EXPECT_FALSE(mav::decode<mav::Heartbeat>(frames[0]).has_value() && M::kInfo.id != 0);
  });
}

TEST(MavlinkRoundTrip, VisitCallsTheFramesMessageType) {
  mav::Encoder encoder(1, 1);
  std::array<std::uint8_t, mav::kMaxFrameLength> out{};
  mav::Parser parser;
  std::vector<std::string> seen;
  mav::for_each_message_type([&]<class M>() {
    const auto frames = parse_all(parser, {out.data(), encoder.encode(mavlink_sample<M>(2), out)});
    ASSERT_EQ(frames.size(), 1u);
    EXPECT_TRUE(mav::visit(frames[0], [&]<class Seen>(const Seen& message) {
      seen.emplace_back(Seen::kInfo.name);
      EXPECT_EQ(mavlink_payload(message), mavlink_payload(mavlink_sample<M>(2)));
    }));
  });
  EXPECT_EQ(seen.size(), 16u);
  EXPECT_EQ(seen.front(), "HEARTBEAT");
  EXPECT_EQ(seen.back(), "MESSAGE_INTERVAL");
}

TEST(MavlinkRoundTrip, StatustextKeepsFiftyCharactersWithoutNul) {
  mav::Statustext text;
  text.severity = 6;
  text.set_text(std::string(60, 'x'));
  EXPECT_EQ(text.text_view().size(), 50u);
  text.set_text("hello");
  EXPECT_EQ(text.text_view(), "hello");
}

TEST(MavlinkSigning, KeyFileThroughTheInputLayer) {
  osprey::test::TempDir dir;
  const std::string hex_key = "000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f";
  const mav::SigningKey key = mav::load_signing_key(dir.write("good.key", hex_key + "\n"));
  for (std::size_t i = 0; i < 32; ++i) EXPECT_EQ(key.bytes[i], i);
  const auto message = [&](const std::filesystem::path& p) {
    try {
      mav::load_signing_key(p);
    } catch (const osprey::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(dir.path() / "missing.key").find("does not exist"), std::string::npos);
  EXPECT_NE(message(dir.path() / "missing.key").find("missing.key"), std::string::npos);
  EXPECT_NE(message(dir.path()).find("is a directory"), std::string::npos);
  EXPECT_NE(message("/dev/zero").find("only regular files"), std::string::npos);
  const std::string big = message(dir.write("big.key", std::string(1000, 'a')));
  EXPECT_NE(big.find("1000 bytes"), std::string::npos) << big;
  EXPECT_NE(big.find("big.key"), std::string::npos) << big;
  const std::string short_key = message(dir.write("short.key", "abcd"));
  EXPECT_NE(short_key.find("expected 64 hexadecimal digits"), std::string::npos) << short_key;
  EXPECT_NE(short_key.find("found 4"), std::string::npos) << short_key;
  EXPECT_NE(message(dir.write("bad.key", std::string(63, 'a') + "g")).find("not one"), std::string::npos);
}

TEST(MavlinkSigning, PassphraseKeyIsSha256) {
  // sha256("secret"), the key node-mavlink's MavLinkPacketSignature.key('secret') makes.
  EXPECT_EQ(hex(mav::SigningKey::from_passphrase("secret").bytes),
            "2bb80d537b1da3e38bd30361aa855686bde0eacd7162fef6a25fe97bf527a25b");
}

TEST(MavlinkSigning, ClockIsStrictlyIncreasingAndSince2015) {
  mav::SigningClock clock;
  std::uint64_t last = clock.next();
  // 2026 is about 11 years after the epoch: 11 * 365 * 86400 * 1e5 ticks of 10 us.
  EXPECT_GT(last, 10ull * 365 * 86400 * 100000);
  EXPECT_LT(last, 1ull << 48);
  for (int i = 0; i < 10000; ++i) {
    const std::uint64_t t = clock.next();
    ASSERT_GT(t, last);
    last = t;
  }
}

namespace osprey::mavlink::px4 {
namespace {

TEST(Px4Modes, CustomModesPackAsPx4sHeartbeatShowsThem) {
  EXPECT_EQ(custom_mode(MainMode::Offboard), 393216u);  // 6 << 16, the documented value
  EXPECT_EQ(mode_name(393216u), "OFFBOARD");
  EXPECT_EQ(mode_name(custom_mode(MainMode::Auto, AutoSubMode::Loiter)), "AUTO.LOITER");
  EXPECT_EQ(mode_name(custom_mode(MainMode::Auto, AutoSubMode::Land)), "AUTO.LAND");
  EXPECT_EQ(main_mode(custom_mode(MainMode::Auto, AutoSubMode::Land)), MainMode::Auto);
  EXPECT_EQ(sub_mode(custom_mode(MainMode::Auto, AutoSubMode::Land)), AutoSubMode::Land);
  EXPECT_EQ(mode_name(0x00090000u), "mode 0x00090000");
  EXPECT_EQ(result_name(2), "DENIED");
  EXPECT_EQ(result_name(42), "result 42");
  EXPECT_EQ(system_state_name(4), "ACTIVE");
  EXPECT_EQ(landed_state_name(2), "IN_AIR");
}

}  // namespace
}  // namespace osprey::mavlink::px4
