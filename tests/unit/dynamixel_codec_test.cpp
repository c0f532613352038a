// The Dynamixel Protocol 2.0 codec without I/O: the CRC, every published example packet both ways
// (encoded byte for byte, and parsed back), byte stuffing both ways, and the streaming parser's
// resynchronisation after garbage, a bad CRC and a truncated packet, each counted.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "osprey/dynamixel/protocol.hpp"
#include "osprey/dynamixel/xm430.hpp"

namespace dxl = osprey::dynamixel;

namespace {

std::vector<std::uint8_t> bytes(const std::string& hex) {
  std::vector<std::uint8_t> out;
  std::istringstream in(hex);
  std::string b;
  while (in >> b) out.push_back(static_cast<std::uint8_t>(std::stoul(b, nullptr, 16)));
  return out;
}

struct Parsed {
  std::uint8_t id, instruction, error;
  std::vector<std::uint8_t> params;
};

std::vector<Parsed> parse_all(dxl::Parser& parser, std::span<const std::uint8_t> input, bool finish = true) {
  std::vector<Parsed> out;
  const auto keep = [&](const dxl::Packet& p) {
    out.push_back({p.id, p.instruction, p.error, std::vector<std::uint8_t>(p.params.begin(), p.params.end())});
  };
  while (const dxl::Packet* p = parser.next(input)) keep(*p);
  if (finish)
    while (const dxl::Packet* p = parser.finish()) keep(*p);
  return out;
}

using Buffer = std::array<std::uint8_t, dxl::kMaxPacketSize>;

std::vector<std::uint8_t> take(const Buffer& b, std::size_t n) { return {b.begin(), b.begin() + n}; }

// The published example packets (ROBOTIS e-Manual, Protocol 2.0; the facts file's golden vectors).
const auto kPing = bytes("FF FF FD 00 01 03 00 01 19 4E");
const auto kPingReply = bytes("FF FF FD 00 01 07 00 55 00 06 04 26 65 5D");
const auto kRead = bytes("FF FF FD 00 01 07 00 02 84 00 04 00 1D 15");
const auto kReadReply = bytes("FF FF FD 00 01 08 00 55 00 A6 00 00 00 8C C0");
const auto kWrite = bytes("FF FF FD 00 01 09 00 03 74 00 00 02 00 00 CA 89");
const auto kTorqueOn = bytes("FF FF FD 00 01 06 00 03 40 00 01 DB 66");
const auto kSyncRead = bytes("FF FF FD 00 FE 09 00 82 84 00 04 00 01 02 CE FA");
const auto kSyncWrite = bytes("FF FF FD 00 FE 11 00 83 74 00 04 00 01 96 00 00 00 02 AA 00 00 00 82 87");

}  // namespace

TEST(DynamixelCrc, CheckValueOfCrc16Buypass) {
  const std::string text = "123456789";
  EXPECT_EQ(dxl::crc16(std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size())), 0xFEE8);
}

TEST(DynamixelEncode, PublishedInstructionPackets) {
  Buffer b{};
  EXPECT_EQ(take(b, dxl::encode_ping(b, 1)), kPing);
  EXPECT_EQ(take(b, dxl::encode_read(b, 1, dxl::xm430::kPresentPosition, 4)), kRead);
  std::uint8_t goal[4];
  dxl::put_u32(goal, 512);
  EXPECT_EQ(take(b, dxl::encode_write(b, 1, dxl::xm430::kGoalPosition, goal)), kWrite);
  const std::uint8_t on[1] = {1};
  EXPECT_EQ(take(b, dxl::encode_write(b, 1, dxl::xm430::kTorqueEnable, on)), kTorqueOn);
  const std::uint8_t ids[2] = {1, 2};
  EXPECT_EQ(take(b, dxl::encode_sync_read(b, dxl::xm430::kPresentPosition, 4, ids)), kSyncRead);
  std::uint8_t data[8];
  dxl::put_u32(data, 150);
  dxl::put_u32(data + 4, 170);
  EXPECT_EQ(take(b, dxl::encode_sync_write(b, dxl::xm430::kGoalPosition, 4, ids, data)), kSyncWrite);
}

TEST(DynamixelEncode, PublishedStatusPackets) {
  Buffer b{};
  std::uint8_t model[3];
  dxl::put_u16(model, dxl::xm430::kModelW210);
  model[2] = 38;
  EXPECT_EQ(take(b, dxl::encode_status(b, 1, 0, model)), kPingReply);
  std::uint8_t value[4];
  dxl::put_u32(value, 166);
  EXPECT_EQ(take(b, dxl::encode_status(b, 1, 0, value)), kReadReply);
}

TEST(DynamixelEncode, RefusesWhatDoesNotFit) {
  std::array<std::uint8_t, 12> small{};
  EXPECT_EQ(dxl::encode_read(small, 1, 132, 4), 0u);  // 14 bytes
  Buffer b{};
  const std::uint8_t ids[2] = {1, 2};
  const std::uint8_t data[7] = {};
  EXPECT_EQ(dxl::encode_sync_write(b, 116, 4, ids, data), 0u);  // 7 != 2 x 4
}

TEST(DynamixelParse, PublishedPacketsParseBack) {
  dxl::Parser instructions(dxl::Accept::Instructions);
  auto got = parse_all(instructions, kSyncWrite);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].id, dxl::kBroadcastId);
  EXPECT_EQ(got[0].instruction, dxl::kSyncWrite);
  EXPECT_EQ(got[0].params, bytes("74 00 04 00 01 96 00 00 00 02 AA 00 00 00"));
  for (const auto* packet : {&kPing, &kRead, &kWrite, &kTorqueOn, &kSyncRead}) {
    got = parse_all(instructions, *packet);
    ASSERT_EQ(got.size(), 1u);
    EXPECT_EQ(got[0].instruction, (*packet)[7]);
  }
  EXPECT_EQ(instructions.stats().packets, 6u);
  EXPECT_EQ(instructions.stats().refused(), 0u);

  dxl::Parser status;
  got = parse_all(status, kPingReply);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].id, 1);
  EXPECT_EQ(got[0].error, 0);
  ASSERT_EQ(got[0].params.size(), 3u);
  EXPECT_EQ(dxl::get_u16(got[0].params, 0), dxl::xm430::kModelW210);
  EXPECT_EQ(got[0].params[2], 38);
  got = parse_all(status, kReadReply);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(dxl::get_u32(got[0].params, 0), 166u);
  // A driver's parser skips instructions (an adapter's echo), counted.
  EXPECT_TRUE(parse_all(status, kPing).empty());
  EXPECT_EQ(status.stats().wrong_kind, 1u);
}

TEST(DynamixelParse, ByteAtATimeIsTheSame) {
  dxl::Parser parser;
  std::size_t packets = 0;
  for (const std::uint8_t b : kReadReply) {
    std::span<const std::uint8_t> one(&b, 1);
    while (parser.next(one)) ++packets;
  }
  EXPECT_EQ(packets, 1u);
}

TEST(DynamixelStuffing, BothWays) {
  // A goal of 0xFDFFFF00: the params hold FF FF FD, sent as FF FF FD FD and LEN counts the extra byte.
  Buffer b{};
  const std::uint8_t data[6] = {0x00, 0xFF, 0xFF, 0xFD, 0x10, 0xFF};
  const std::size_t n = dxl::encode_write(b, 3, 116, data);
  const auto packet = take(b, n);
  EXPECT_EQ(n, 7u + 1 + 2 + 6 + 1 + 2);
  EXPECT_EQ(dxl::get_u16(packet, 5), 1 + 2 + 6 + 1 + 2);
  EXPECT_EQ(std::vector<std::uint8_t>(packet.begin() + 10, packet.begin() + 17), bytes("00 FF FF FD FD 10 FF"));
  dxl::Parser parser(dxl::Accept::Instructions);
  const auto got = parse_all(parser, packet);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].params, bytes("74 00 00 FF FF FD 10 FF"));
  // A status packet too, with the pattern twice and a lone FF FF FF FD.
  const std::uint8_t tricky[8] = {0xFF, 0xFF, 0xFD, 0xFF, 0xFF, 0xFF, 0xFD, 0x01};
  const std::size_t m = dxl::encode_status(b, 7, 0, tricky);
  EXPECT_EQ(m, 7u + 2 + 8 + 2 + 2);
  dxl::Parser status;
  const auto back = parse_all(status, take(b, m));
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].params, std::vector<std::uint8_t>(tricky, tricky + 8));
}

TEST(DynamixelStuffing, MissingStuffedByteIsRefused) {
  // FF FF FD 10 inside the params with a CRC that is right for those bytes: a broken sender.
  auto packet = bytes("FF FF FD 00 01 08 00 55 00 FF FF FD 10 00 00");
  const std::uint16_t crc = dxl::crc16(std::span<const std::uint8_t>(packet.data(), packet.size() - 2));
  dxl::put_u16(packet.data() + packet.size() - 2, crc);
  dxl::Parser parser;
  EXPECT_TRUE(parse_all(parser, packet).empty());
  EXPECT_EQ(parser.stats().bad_stuffing, 1u);
}

TEST(DynamixelParse, ResynchronisesAndCountsEachKind) {
  dxl::Parser parser;
  std::vector<std::uint8_t> stream = bytes("00 13 FF 37 FF FF");  // 6 bytes of garbage
  const auto append = [&](const std::vector<std::uint8_t>& p) { stream.insert(stream.end(), p.begin(), p.end()); };
  append(kPingReply);
  auto bad = kReadReply;
  bad[9] ^= 0x01;  // a flipped bit: bad CRC
  append(bad);
  append(kReadReply);
  append(std::vector<std::uint8_t>(kPingReply.begin(), kPingReply.begin() + 9));  // cut short
  append(kReadReply);
  auto huge = bytes("FF FF FD 00 01 FF 7F 55 00");  // LEN 0x7FFF
  append(huge);
  append(kPingReply);
  const auto got = parse_all(parser, stream);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0].params.size(), 3u);
  EXPECT_EQ(dxl::get_u32(got[1].params, 0), 166u);
  EXPECT_EQ(dxl::get_u32(got[2].params, 0), 166u);
  EXPECT_EQ(got[3].params.size(), 3u);
  const auto& s = parser.stats();
  EXPECT_EQ(s.packets, 4u);
  EXPECT_EQ(s.bad_crc, 1u);
  EXPECT_EQ(s.truncated, 1u);
  EXPECT_EQ(s.oversized, 1u);
  EXPECT_EQ(s.garbage_bytes, 6u + 2);  // the leading 6, and the 55 00 after the oversized header
}

TEST(DynamixelParse, PartialPacketAtTheEndIsTruncated) {
  dxl::Parser parser;
  const std::vector<std::uint8_t> part(kReadReply.begin(), kReadReply.begin() + 12);
  EXPECT_TRUE(parse_all(parser, part, false).empty());
  EXPECT_EQ(parser.stats().truncated, 0u);  // still waiting for the rest
  EXPECT_EQ(parser.finish(), nullptr);
  EXPECT_EQ(parser.stats().truncated, 1u);
  EXPECT_EQ(parser.buffered(), 0u);
}

TEST(DynamixelParse, StatusFromAnImpossibleIdIsRefused) {
  Buffer b{};
  const std::size_t n = dxl::encode_status(b, 0xFD, 0, {});
  dxl::Parser parser;
  EXPECT_TRUE(parse_all(parser, take(b, n)).empty());
  EXPECT_EQ(parser.stats().bad_header, 1u);
}

TEST(DynamixelErrors, NamesTheErrorByte) {
  EXPECT_EQ(dxl::describe_error(0), "no error");
  EXPECT_EQ(dxl::describe_error(dxl::kErrorDataRange), "data range error");
  EXPECT_EQ(dxl::describe_error(dxl::kErrorAlert), "hardware alert");
  EXPECT_EQ(dxl::describe_error(dxl::kErrorAlert | dxl::kErrorDataLimit), "hardware alert, data limit error");
  EXPECT_EQ(dxl::xm430::hardware_error_text(dxl::xm430::kHwOverload | dxl::xm430::kHwInputVoltage),
            "overload, input voltage");
}

TEST(Xm430Units, TicksAndRadiansBothWays) {
  EXPECT_EQ(dxl::xm430::radians_from_ticks(2048), 0.0);
  EXPECT_NEAR(dxl::xm430::radians_from_ticks(3072), std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(dxl::xm430::radians_from_ticks(0), -std::numbers::pi, 1e-12);
  for (const int t : {0, 1, 1000, 2048, 3000, 4095})
    EXPECT_EQ(dxl::xm430::ticks_from_radians(dxl::xm430::radians_from_ticks(t)), t);
  EXPECT_NEAR(dxl::xm430::rad_per_s_from_units(100), 100 * 0.229 * 2 * std::numbers::pi / 60, 1e-12);
  EXPECT_EQ(dxl::xm430::units_from_amperes(1.0), 372);
  EXPECT_EQ(dxl::xm430::units_from_amperes(100.0), dxl::xm430::kMaxCurrentUnits);
}
