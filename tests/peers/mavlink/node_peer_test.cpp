// osprey's MAVLink codec against an independent implementation, node-mavlink 2.3.0 (peer.js), over
// UDP on 127.0.0.1: every message of the codec, unsigned and signed, with and without its extension
// fields, goes osprey -> node-mavlink (decoded there, fields compared by their MAVLink names, the
// signature checked) and node-mavlink -> osprey (node-mavlink re-encodes what it decoded as a v2, a
// signed v2 and a v1 frame; osprey decodes them, and the v2 frames must be byte for byte the ones
// osprey made). Needs Node.js and `scripts/osprey-dev deps` (npm ci here); skips only without node.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "../../dds/child_process.hpp"
#include "../../support/mavlink_samples.hpp"
#include "../../support/paths.hpp"
#include "osprey/mavlink/encoder.hpp"
#include "osprey/mavlink/parser.hpp"
#include "osprey/transport/udp.hpp"

namespace mav = osprey::mavlink;
namespace fs = std::filesystem;
using namespace std::chrono_literals;
using Bytes = std::vector<std::uint8_t>;
using nlohmann::json;

namespace {

/// `node` on PATH, or empty.
fs::path find_node() {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path != nullptr ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const fs::path candidate = fs::path(dir) / "node";
    if (!dir.empty() && ::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return {};
}

template <class T>
void expect_value(const T& v, const json& j, std::string_view name) {
  SCOPED_TRACE(std::string(name));
  if constexpr (std::is_same_v<T, std::uint64_t> || std::is_same_v<T, std::int64_t>) {
    EXPECT_EQ(j.get<std::string>(), std::to_string(v));  // a BigInt in node-mavlink
  } else if constexpr (std::is_floating_point_v<T>) {
    EXPECT_EQ(j.get<double>(), static_cast<double>(v));
  } else {
    EXPECT_EQ(j.get<long long>(), static_cast<long long>(v));
  }
}

template <std::size_t N>
void expect_value(const std::array<char, N>& v, const json& j, std::string_view name) {
  std::size_t n = 0;
  while (n < N && v[n] != '\0') ++n;
  EXPECT_EQ(j.get<std::string>(), std::string(v.data(), n)) << name;
}

template <class T, std::size_t N>
void expect_value(const std::array<T, N>& v, const json& j, std::string_view name) {
  ASSERT_TRUE(j.is_array()) << name;
  ASSERT_EQ(j.size(), N) << name;
  for (std::size_t i = 0; i < N; ++i) expect_value(v[i], j[i], name);
}

/// Every field of `m` under its MAVLink name in node-mavlink's decode.
template <class M>
void expect_fields(const M& m, const json& fields) {
  std::size_t count = 0;
  M::fields(m, [&](std::string_view, const auto&) { ++count; });
  ASSERT_EQ(fields.size(), count);
  M::fields(m, [&](std::string_view name, const auto& v) {
    ASSERT_TRUE(fields.contains(std::string(name))) << name;
    expect_value(v, fields[std::string(name)], name);
  });
}

class NodePeer : public ::testing::Test {
 protected:
  void SetUp() override {
    node_ = find_node();
    if (node_.empty()) GTEST_SKIP() << "node (Node.js) is not on PATH: the node-mavlink peer test needs it";
    const fs::path peer_dir = osprey::test::source_path("tests/peers/mavlink");
    ASSERT_TRUE(fs::exists(peer_dir / "node_modules/node-mavlink/package.json"))
        << "node-mavlink is not installed in " << peer_dir << ": run scripts/osprey-dev deps (npm ci there)";
    key_ = mav::SigningKey::from_passphrase("osprey node-mavlink peer");
    stderr_path_ = (dir_.path() / "peer.stderr").string();
    peer_ = std::make_unique<osprey::test::ChildProcess>(
        std::vector<std::string>{node_.string(), (peer_dir / "peer.js").string(), std::to_string(udp_.local_port()),
                                 osprey::test::hex(key_.bytes)},
        std::vector<std::string>{}, stderr_path_);
    ASSERT_TRUE(peer_->started());
    const auto ready = peer_->read_line(20s);
    ASSERT_TRUE(ready.has_value()) << "the peer did not start: " << osprey::test::read_file(stderr_path_);
    const json j = json::parse(*ready);
    sockaddr_in remote{};
    remote.sin_family = AF_INET;
    remote.sin_port = htons(static_cast<std::uint16_t>(j.at("ready").get<int>()));
    remote.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    udp_.set_remote(remote);
  }

  /// The next `count` datagrams from the peer (5 s at most).
  std::vector<Bytes> receive(std::size_t count) {
    std::vector<Bytes> out;
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    std::array<std::uint8_t, 1024> buffer{};
    while (out.size() < count && std::chrono::steady_clock::now() < deadline) {
      if (!udp_.wait_readable(100ms)) continue;
      const std::size_t n = udp_.read(buffer);
      if (n > 0) out.emplace_back(buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(n));
    }
    return out;
  }

  /// The one frame of a datagram, parsed by `parser`.
  static std::optional<mav::Frame> parse(mav::Parser& parser, const Bytes& datagram) {
    std::span<const std::uint8_t> in(datagram);
    std::optional<mav::Frame> frame;
    if (const mav::Frame* f = parser.next(in)) frame = *f;
    while (parser.finish() != nullptr) {}
    return frame;
  }

  /// One exchange: `message` from osprey (signed or not), node-mavlink's decode, and its three echoes.
  template <class M>
  void exchange(const M& message, bool sign) {
    const std::uint8_t seq = sequence_++;
    mav::Encoder encoder(42, 191);
    encoder.set_next_sequence(seq);
    if (sign) encoder.enable_signing(key_, 5);
    const std::uint64_t timestamp = 100 * (1000000 + static_cast<std::uint64_t>(++timestamps_));
    std::array<std::uint8_t, mav::kMaxFrameLength> out{};
    const std::size_t n = encoder.encode_at(message, out, timestamp);
    const Bytes sent(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n));
    mav::Encoder plain(42, 191);
    plain.set_next_sequence(seq);
    const std::size_t plain_n = plain.encode(message, out);
    const Bytes unsigned_frame(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(plain_n));
    ASSERT_TRUE(udp_.write(sent));

    // osprey -> node-mavlink
    const auto line = peer_->read_line(5s);
    ASSERT_TRUE(line.has_value()) << "no answer from the peer: " << osprey::test::read_file(stderr_path_);
    const json j = json::parse(*line);
    ASSERT_FALSE(j.contains("error")) << *line;
    EXPECT_EQ(j.at("name").get<std::string>(), M::kInfo.name);
    EXPECT_EQ(j.at("msgid").get<std::uint32_t>(), M::kInfo.id);
    EXPECT_EQ(j.at("seq").get<int>(), seq);
    EXPECT_EQ(j.at("sysid").get<int>(), 42);
    EXPECT_EQ(j.at("compid").get<int>(), 191);
    EXPECT_EQ(j.at("signed").get<bool>(), sign);
    if (sign) {
      EXPECT_TRUE(j.at("signature_ok").get<bool>()) << *line;
      EXPECT_EQ(j.at("link_id").get<int>(), 5);
      EXPECT_EQ(j.at("timestamp").get<std::uint64_t>(), timestamp);
    }
    expect_fields(message, j.at("fields"));

    // node-mavlink -> osprey
    const std::size_t expected = M::kInfo.id < 256 ? 3 : 2;
    const auto echoes = receive(expected);
    ASSERT_EQ(echoes.size(), expected);
    mav::Parser open;
    mav::Parser signed_only(mav::ParserConfig{.signing_key = key_});
    const auto v2 = parse(open, echoes[0]);
    ASSERT_TRUE(v2.has_value()) << osprey::test::hex(echoes[0]);
    EXPECT_EQ(v2->version, 2);
    EXPECT_FALSE(v2->is_signed);
    EXPECT_EQ(osprey::test::hex(echoes[0]), osprey::test::hex(unsigned_frame));  // byte for byte
    EXPECT_EQ(osprey::test::mavlink_payload(*mav::decode<M>(*v2)), osprey::test::mavlink_payload(message));

    const auto s = parse(signed_only, echoes[1]);
    ASSERT_TRUE(s.has_value()) << "node-mavlink's signed frame refused: " << osprey::test::hex(echoes[1]);
    EXPECT_TRUE(s->is_signed);
    if (sign) {
      EXPECT_EQ(osprey::test::hex(echoes[1]), osprey::test::hex(sent));  // same key, link, timestamp
    }
    EXPECT_EQ(osprey::test::mavlink_payload(*mav::decode<M>(*s)), osprey::test::mavlink_payload(message));

    if (expected == 3) {
      const auto v1 = parse(open, echoes[2]);
      ASSERT_TRUE(v1.has_value()) << osprey::test::hex(echoes[2]);
      EXPECT_EQ(v1->version, 1);
      EXPECT_EQ(v1->sequence, seq);
      // node-mavlink writes extension fields into v1 frames too (its v1 length is the full one).
      EXPECT_EQ(osprey::test::mavlink_payload(*mav::decode<M>(*v1)), osprey::test::mavlink_payload(message));
    }
    EXPECT_EQ(open.stats().refused_frames(), 0u);
    EXPECT_EQ(signed_only.stats().refused_frames(), 0u);
    ++exchanges_;
  }

  fs::path node_;
  osprey::test::TempDir dir_;
  std::string stderr_path_;
  osprey::transport::UdpTransport udp_{"udp://127.0.0.1:0"};
  mav::SigningKey key_;
  std::unique_ptr<osprey::test::ChildProcess> peer_;
  std::uint8_t sequence_ = 0;
  int timestamps_ = 0;
  int exchanges_ = 0;
};

}  // namespace

TEST_F(NodePeer, EveryMessageBothWaysUnsignedAndSigned) {
  mav::for_each_message_type([&]<class M>() {
    SCOPED_TRACE(std::string(M::kInfo.name));
    const M full = osprey::test::mavlink_sample<M>(5);
    const M base_only = osprey::test::without_extensions(full);  // truncated on the wire
    for (bool sign : {false, true}) {
      exchange(full, sign);
      exchange(base_only, sign);
    }
  });
  EXPECT_EQ(exchanges_, 16 * 4);
}

TEST_F(NodePeer, GoldenFramesOfTheReference) {
  // The two frames of the reference notes, both through node-mavlink.
  mav::Heartbeat hb;
  hb.type = 18;
  hb.autopilot = 8;
  hb.system_status = 4;
  exchange(hb, false);
  mav::SetAttitudeTarget sp;
  sp.time_boot_ms = 1000;
  sp.thrust = 0.5f;
  sp.target_system = 1;
  sp.target_component = 1;
  sp.type_mask = 7;
  exchange(sp, false);
  exchange(sp, true);
}
