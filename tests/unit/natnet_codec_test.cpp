// The NatNet codec (osprey/natnet/protocol.hpp): each message both ways, frames of 3.0, 3.1 and
// 4.1 (their layouts differ: 4.1's byte counts and assets, 4.x's precision timestamp), the
// sections a client skips, and each refusal counted (truncated, oversized, malformed, unknown id,
// unsupported version), never read past the datagram.
#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <vector>

#include "osprey/natnet/multicast.hpp"
#include "osprey/natnet/protocol.hpp"
#include "osprey/value.hpp"

namespace nn = osprey::natnet;

namespace {

constexpr nn::Version k30{3, 0, 0, 0};
constexpr nn::Version k31{3, 1, 0, 0};
constexpr nn::Version k41{4, 1, 0, 0};

nn::Frame sample_frame() {
  nn::Frame f;
  f.frame_number = 4242;
  f.rigid_bodies_kept = 2;
  f.rigid_bodies[0] = {1, {0.5f, 1.25f, -2.0f}, {0.0f, 0.70710678f, 0.0f, 0.70710678f}, 0.0003f, 1};
  f.rigid_bodies[1] = {7, {0, 0, 0}, {0, 0, 0, 0}, 0.0f, 0};  // untracked
  f.timecode = 11;
  f.timecode_sub = 3;
  f.timestamp = 12.5;
  f.mid_exposure = 1'000'000;
  f.data_received = 1'020'000;
  f.transmit = 1'050'000;
  f.precision_seconds = 77;
  f.precision_fraction = 9;
  f.params = 0;
  f.has_eod = true;
  return f;
}

std::vector<std::uint8_t> encoded_frame(const nn::Version& v, const nn::FrameExtras& extras = {}) {
  std::vector<std::uint8_t> out(nn::kMaxPacketSize);
  const std::size_t n = nn::encode_frame(out, sample_frame(), v, extras);
  out.resize(n);
  return out;
}

}  // namespace

TEST(NatNetCodec, VersionsParseAndCompare) {
  nn::Version v;
  ASSERT_TRUE(nn::parse_version("4.1", v));
  EXPECT_EQ(v, k41);
  EXPECT_TRUE(v.has_section_sizes());
  ASSERT_TRUE(nn::parse_version("3.0.0.0", v));
  EXPECT_FALSE(v.has_section_sizes());
  EXPECT_TRUE(v.supported());
  EXPECT_FALSE(nn::parse_version("4", v));
  EXPECT_FALSE(nn::parse_version("4.x", v));
  EXPECT_FALSE(nn::parse_version("4.1.", v));
  EXPECT_FALSE(nn::parse_version("300.1", v));
  EXPECT_EQ(k41.text(), "4.1.0.0");
}

TEST(NatNetCodec, ConnectCarriesPingAndTheRequestedVersion) {
  std::array<std::uint8_t, 400> out{};
  const std::size_t n = nn::encode_connect(out, k41);
  ASSERT_EQ(n, nn::kHeaderSize + nn::kConnectPayloadSize);
  EXPECT_EQ(out[0], 0);
  EXPECT_EQ(out[2] | (out[3] << 8), 271);
  EXPECT_EQ(std::memcmp(out.data() + 4, "Ping", 4), 0);
  EXPECT_EQ(out[4 + 265], 4);
  EXPECT_EQ(out[4 + 266], 1);
  nn::Parser p;
  ASSERT_EQ(p.parse({out.data(), n}), nn::Kind::Connect);
  EXPECT_EQ(p.requested_version(), k41);
}

TEST(NatNetCodec, ServerInfoWithAndWithoutConnectionInfo) {
  nn::ServerInfo s;
  s.app_name = "Motive";
  s.app_version = {3, 1, 0, 0};
  s.natnet = k41;
  s.has_connection_info = true;
  s.clock_frequency = 10'000'000;
  s.data_port = 1511;
  s.multicast = false;
  std::array<std::uint8_t, 512> out{};
  std::size_t n = nn::encode_server_info(out, s);
  ASSERT_EQ(n, nn::kHeaderSize + nn::kServerInfoSize);
  nn::Parser p;
  ASSERT_EQ(p.parse({out.data(), n}), nn::Kind::ServerInfo);
  EXPECT_EQ(p.server_info().app_name, "Motive");
  EXPECT_EQ(p.server_info().natnet, k41);
  EXPECT_TRUE(p.server_info().has_connection_info);
  EXPECT_EQ(p.server_info().clock_frequency, 10'000'000u);
  EXPECT_EQ(p.server_info().data_port, 1511);
  EXPECT_EQ(p.version(), k41);  // followed

  s.has_connection_info = false;
  s.natnet = k30;
  n = nn::encode_server_info(out, s);
  ASSERT_EQ(n, nn::kHeaderSize + nn::kServerInfoCommonSize);
  ASSERT_EQ(p.parse({out.data(), n}), nn::Kind::ServerInfo);
  EXPECT_FALSE(p.server_info().has_connection_info);
  EXPECT_EQ(p.version(), k30);

  // Shorter than name + versions: truncated.
  out[2] = 100;
  out[3] = 0;
  EXPECT_EQ(p.parse({out.data(), 104}), nn::Kind::Refused);
  EXPECT_EQ(p.stats().truncated, 1u);
}

TEST(NatNetCodec, ModelDefRigidBodiesInEachVersion) {
  const std::vector<nn::RigidBodyDescription> bodies = {{"base", 1, -1, {0, 0, 0}}, {"bottle", 2, -1, {0.1f, 0, 0}}};
  for (const nn::Version& v : {k30, k31, k41}) {
    std::vector<std::uint8_t> out(4096);
    const std::size_t n = nn::encode_model_def(out, bodies, v);
    ASSERT_GT(n, 0u);
    nn::Parser p;
    p.set_version(v);
    ASSERT_EQ(p.parse({out.data(), n}), nn::Kind::ModelDef) << v.text() << p.last_refusal();
    ASSERT_EQ(p.model_def().rigid_bodies.size(), 2u);
    EXPECT_EQ(p.model_def().rigid_bodies[1].name, "bottle");
    EXPECT_EQ(p.model_def().rigid_bodies[1].id, 2);
    EXPECT_FLOAT_EQ(p.model_def().rigid_bodies[1].offset[0], 0.1f);
  }
}

TEST(NatNetCodec, FramesOfEachVersionRoundTrip) {
  for (const nn::Version& v : {k30, k31, k41}) {
    const auto bytes = encoded_frame(v, {4, 3, 5});
    nn::Parser p;
    p.set_version(v);
    ASSERT_EQ(p.parse(bytes), nn::Kind::Frame) << v.text() << ": " << p.last_refusal();
    const nn::Frame& f = p.frame();
    EXPECT_EQ(f.frame_number, 4242);
    EXPECT_EQ(f.marker_sets, 1);
    EXPECT_EQ(f.unlabeled_markers, 3);
    EXPECT_EQ(f.labeled_markers, 5);
    ASSERT_EQ(f.bodies().size(), 2u);
    EXPECT_EQ(f.bodies()[0].id, 1);
    EXPECT_FLOAT_EQ(f.bodies()[0].position[1], 1.25f);
    EXPECT_FLOAT_EQ(f.bodies()[0].orientation[3], 0.70710678f);
    EXPECT_FLOAT_EQ(f.bodies()[0].mean_error, 0.0003f);
    EXPECT_TRUE(f.bodies()[0].tracking_valid());
    EXPECT_FALSE(f.bodies()[1].tracking_valid());
    EXPECT_EQ(f.find(7), &f.bodies()[1]);
    EXPECT_EQ(f.find(3), nullptr);
    EXPECT_EQ(f.timecode, 11u);
    EXPECT_DOUBLE_EQ(f.timestamp, 12.5);
    EXPECT_EQ(f.mid_exposure, 1'000'000u);
    EXPECT_EQ(f.transmit, 1'050'000u);
    EXPECT_EQ(f.precision_seconds, v.major >= 4 ? 77u : 0u);
    EXPECT_TRUE(f.has_eod);
    EXPECT_EQ(p.stats().refused(), 0u);
  }
  // The same bytes read by the wrong version are refused, not misread into bodies.
  const auto b41 = encoded_frame(k41, {4, 3, 5});
  nn::Parser p;
  p.set_version(k30);
  EXPECT_EQ(p.parse(b41), nn::Kind::Refused);
}

TEST(NatNetCodec, FrameBeforeAnyServerInfoIsUnsupported) {
  const auto bytes = encoded_frame(k41);
  nn::Parser p;
  EXPECT_EQ(p.parse(bytes), nn::Kind::Refused);
  EXPECT_EQ(p.stats().unsupported, 1u);
  p.set_version(nn::Version{2, 9, 0, 0});
  EXPECT_EQ(p.parse(bytes), nn::Kind::Refused);
  EXPECT_EQ(p.stats().unsupported, 2u);
}

TEST(NatNetCodec, EveryTruncationOfAFrameIsRefusedAndCounted) {
  for (const nn::Version& v : {k30, k31, k41}) {
    auto bytes = encoded_frame(v, {2, 2, 2});
    bytes.resize(bytes.size() - 4);  // without eod: still a whole frame
    const std::size_t payload = bytes.size() - nn::kHeaderSize;
    nn::Parser p;
    p.set_version(v);
    // Cut at every length, with the header's size made to agree (what a sender that cut its own
    // frame would send): each is truncated, never read past.
    for (std::size_t cut = 0; cut < payload; ++cut) {
      std::vector<std::uint8_t> b(bytes.begin(), bytes.begin() + static_cast<long>(nn::kHeaderSize + cut));
      b[2] = static_cast<std::uint8_t>(cut & 0xFF);
      b[3] = static_cast<std::uint8_t>(cut >> 8);
      ASSERT_EQ(p.parse(b), nn::Kind::Refused) << v.text() << " cut at " << cut;
    }
    EXPECT_EQ(p.stats().truncated + p.stats().malformed, payload);
    EXPECT_EQ(p.stats().frames, 0u);
  }
}

TEST(NatNetCodec, HeaderSizeMismatchesAreTruncatedOrOversized) {
  auto bytes = encoded_frame(k41);
  nn::Parser p;
  p.set_version(k41);
  EXPECT_EQ(p.parse({bytes.data(), bytes.size() - 1}), nn::Kind::Refused);
  EXPECT_EQ(p.stats().truncated, 1u);
  bytes.push_back(0xAB);
  EXPECT_EQ(p.parse(bytes), nn::Kind::Refused);
  EXPECT_EQ(p.stats().oversized, 1u);
  EXPECT_EQ(p.parse({bytes.data(), 3}), nn::Kind::Refused);
  EXPECT_EQ(p.stats().truncated, 2u);
  std::vector<std::uint8_t> huge(nn::kMaxPacketSize + 1, 0);
  EXPECT_EQ(p.parse(huge), nn::Kind::Refused);
  EXPECT_EQ(p.stats().oversized, 2u);
}

TEST(NatNetCodec, ACountPastTheEndIsTruncatedAndANegativeOneMalformed) {
  auto bytes = encoded_frame(k31);
  nn::Parser p;
  p.set_version(k31);
  // Rigid body count at offset 4 (header) + 4 (frame) + 4 (marker sets 0) + 4 (markers 0).
  const std::size_t at = 4 + 4 + 4 + 4;
  bytes[at] = 0xFF;
  bytes[at + 1] = 0xFF;
  bytes[at + 2] = 0xFF;
  bytes[at + 3] = 0x7F;
  EXPECT_EQ(p.parse(bytes), nn::Kind::Refused);
  EXPECT_EQ(p.stats().truncated, 1u);
  bytes[at + 3] = 0xFF;  // -1
  EXPECT_EQ(p.parse(bytes), nn::Kind::Refused);
  EXPECT_EQ(p.stats().malformed, 1u);
}

TEST(NatNetCodec, A41SectionSizeThatDisagreesIsMalformed) {
  auto bytes = encoded_frame(k41);
  nn::Parser p;
  p.set_version(k41);
  // Marker sets: count at 8, byte count at 12 (0); claim 4 bytes that belong to the next section.
  bytes[12] = 4;
  EXPECT_EQ(p.parse(bytes), nn::Kind::Refused);
  EXPECT_EQ(p.stats().malformed, 1u);
}

TEST(NatNetCodec, MoreRigidBodiesThanKeptAreCountedDropped) {
  nn::Frame f = sample_frame();
  std::vector<std::uint8_t> out(nn::kMaxPacketSize);
  // Encode 64 then append 6 more by hand into the count: simpler to build with the encoder twice.
  f.rigid_bodies_kept = nn::kMaxRigidBodies;
  for (std::size_t i = 0; i < nn::kMaxRigidBodies; ++i) f.rigid_bodies[i].id = static_cast<std::int32_t>(i + 1);
  const std::size_t n = nn::encode_frame(out, f, k30);
  out.resize(n);
  // Rigid body count at 16; insert two more bodies after the 64th.
  const std::size_t bodies_end = 20 + nn::kMaxRigidBodies * nn::kRigidBodySize;
  out.insert(out.begin() + static_cast<long>(bodies_end), 2 * nn::kRigidBodySize, 0);
  out[16] = static_cast<std::uint8_t>(nn::kMaxRigidBodies + 2);
  const std::size_t size = out.size() - 4;
  out[2] = static_cast<std::uint8_t>(size & 0xFF);
  out[3] = static_cast<std::uint8_t>(size >> 8);
  nn::Parser p;
  p.set_version(k30);
  ASSERT_EQ(p.parse(out), nn::Kind::Frame) << p.last_refusal();
  EXPECT_EQ(p.frame().rigid_body_count, 66);
  EXPECT_EQ(p.frame().bodies().size(), nn::kMaxRigidBodies);
  EXPECT_EQ(p.stats().rigid_bodies_dropped, 2u);
}

TEST(NatNetCodec, KeepAliveEchoAndUnknownIds) {
  std::array<std::uint8_t, 64> out{};
  nn::Parser p;
  std::size_t n = nn::encode_keep_alive(out);
  ASSERT_EQ(n, 4u);
  EXPECT_EQ(p.parse({out.data(), n}), nn::Kind::KeepAlive);
  n = nn::encode_request_model_def(out);
  EXPECT_EQ(p.parse({out.data(), n}), nn::Kind::RequestModelDef);
  n = nn::encode_echo_request(out, 123456789);
  ASSERT_EQ(p.parse({out.data(), n}), nn::Kind::EchoRequest);
  EXPECT_EQ(p.echo_client(), 123456789u);
  n = nn::encode_echo_response(out, 5, 99);
  ASSERT_EQ(p.parse({out.data(), n}), nn::Kind::EchoResponse);
  EXPECT_EQ(p.echo_client(), 5u);
  EXPECT_EQ(p.echo_server(), 99u);
  const std::array<std::uint8_t, 4> unknown = {55, 0, 0, 0};
  EXPECT_EQ(p.parse(unknown), nn::Kind::Refused);
  EXPECT_EQ(p.stats().unknown_ids, 1u);
  EXPECT_EQ(p.last_id(), 55);
}

TEST(NatNetCodec, EncodersRefuseWhatDoesNotFit) {
  std::array<std::uint8_t, 100> small{};
  EXPECT_EQ(nn::encode_connect(small, k41), 0u);
  EXPECT_EQ(nn::encode_frame(small, sample_frame(), k41, {10, 10, 10}), 0u);
}

TEST(NatNetMulticast, MembershipIsOnTheNamedInterfaceOnly) {
  const ip_mreq m = nn::multicast_membership("239.255.42.99", "192.168.1.20");
  EXPECT_EQ(ntohl(m.imr_multiaddr.s_addr), 0xEFFF2A63u);
  EXPECT_EQ(ntohl(m.imr_interface.s_addr), 0xC0A80114u);
  EXPECT_THROW(nn::multicast_membership("239.255.42.99", "0.0.0.0"), osprey::InputError);
  EXPECT_THROW(nn::multicast_membership("239.255.42.99", ""), osprey::InputError);
  EXPECT_THROW(nn::multicast_membership("10.0.0.1", "192.168.1.20"), osprey::InputError);
  EXPECT_THROW(nn::multicast_membership("239.255.42.99", "eth0"), osprey::InputError);
  try {
    nn::multicast_membership("239.255.42.99", "0.0.0.0");
  } catch (const osprey::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("multicast_interface"), std::string::npos) << e.what();
  }
}
