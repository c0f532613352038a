// osprey's NatNet codec and UDP transport against an independent implementation: a NatNet server in
// Python (natnet_server.py, standard library only) on 127.0.0.1. The client's side does what the
// natnet driver does (NAT_CONNECT, SERVERINFO, REQUEST_MODELDEF, frames) for streams of NatNet 3.0,
// 3.1 and 4.1, and checks every value the script sent: rigid bodies (tracked and not), the sections
// it skips (marker sets, unlabeled and labeled markers, skeletons, assets, force plates, devices),
// the suffix's timestamps; then the packets the server spoils on request are refused and counted.
// Skips only when python3 is not there.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "../../dds/child_process.hpp"
#include "../../support/paths.hpp"
#include "osprey/natnet/protocol.hpp"
#include "osprey/natnet/up_axis.hpp"
#include "osprey/transport/udp.hpp"

namespace nn = osprey::natnet;
using namespace std::chrono_literals;

namespace {

struct Case {
  const char* version;
  bool connection_info;
};

class NatNetPeer : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    if (::access("/usr/bin/python3", X_OK) != 0) GTEST_SKIP() << "python3 is not installed";
    const std::string script = (osprey::test::source_dir() / "tests/peers/natnet/natnet_server.py").string();
    std::vector<std::string> argv = {"/usr/bin/python3", script, "--version", GetParam().version};
    if (!GetParam().connection_info) argv.emplace_back("--no-connection-info");
    peer_ = std::make_unique<osprey::test::ChildProcess>(argv);
    ASSERT_TRUE(peer_->started());
    const auto line = peer_->read_line(10s);
    ASSERT_TRUE(line && line->rfind("PORT ", 0) == 0) << (line ? *line : "no line from natnet_server.py");
    udp_ = std::make_unique<osprey::transport::UdpTransport>("udp://127.0.0.1:0?remote=127.0.0.1:" + line->substr(5));
  }

  void send(std::size_t n) { ASSERT_TRUE(udp_->write(std::span<const std::uint8_t>(out_.data(), n))); }
  void request(const std::string& command) {
    std::vector<std::uint8_t> m = {nn::kRequest, 0, static_cast<std::uint8_t>(command.size() + 1), 0};
    m.insert(m.end(), command.begin(), command.end());
    m.push_back(0);
    ASSERT_TRUE(udp_->write(m));
  }
  /// The next datagram within a generous timeout, parsed; Refused also when none came.
  nn::Kind receive() {
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (std::chrono::steady_clock::now() < deadline) {
      if (const std::size_t n = udp_->read(in_)) return parser_.parse({in_.data(), n});
      std::this_thread::sleep_for(1ms);
    }
    ADD_FAILURE() << "nothing from the peer within 5 s";
    return nn::Kind::Refused;
  }
  void connect() {
    send(nn::encode_connect(out_, nn::Version{4, 1, 0, 0}));
    ASSERT_EQ(receive(), nn::Kind::ServerInfo);
  }

  std::unique_ptr<osprey::test::ChildProcess> peer_;
  std::unique_ptr<osprey::transport::UdpTransport> udp_;
  nn::Parser parser_;
  std::array<std::uint8_t, nn::kMaxPacketSize> in_{};
  std::array<std::uint8_t, 512> out_{};
};

}  // namespace

TEST_P(NatNetPeer, ServerInfoGivesTheStreamsVersion) {
  connect();
  const nn::ServerInfo& s = parser_.server_info();
  EXPECT_EQ(s.app_name, "Motive");
  nn::Version expected;
  ASSERT_TRUE(nn::parse_version(GetParam().version, expected));
  EXPECT_EQ(s.natnet, expected);
  EXPECT_EQ(parser_.version(), expected);
  EXPECT_EQ(s.has_connection_info, GetParam().connection_info);
  if (GetParam().connection_info) {
    EXPECT_EQ(s.clock_frequency, 10'000'000u);
    EXPECT_FALSE(s.multicast);
    EXPECT_EQ(s.multicast_group, (std::array<std::uint8_t, 4>{239, 255, 42, 99}));
  }
}

TEST_P(NatNetPeer, ModelDefNamesTheRigidBodiesAndSkipsTheRest) {
  connect();
  send(nn::encode_request_model_def(out_));
  ASSERT_EQ(receive(), nn::Kind::ModelDef) << parser_.last_refusal();
  const nn::ModelDef& m = parser_.model_def();
  EXPECT_EQ(m.datasets, 8u);  // marker set, 3 rigid bodies, skeleton, camera, force plate, device
  ASSERT_EQ(m.rigid_bodies.size(), 3u);
  EXPECT_EQ(m.rigid_bodies[0].name, "base");
  EXPECT_EQ(m.rigid_bodies[0].id, 1);
  EXPECT_EQ(m.rigid_bodies[1].name, "bottle");
  EXPECT_EQ(m.rigid_bodies[2].name, "ghost");
  EXPECT_EQ(m.rigid_bodies[2].parent_id, -1);
}

TEST_P(NatNetPeer, FramesCarryWhatTheServerSent) {
  connect();
  request("frame");
  ASSERT_EQ(receive(), nn::Kind::Frame) << parser_.last_refusal();
  const nn::Frame& f = parser_.frame();
  EXPECT_EQ(f.frame_number, 1);
  EXPECT_EQ(f.marker_sets, 2);
  EXPECT_EQ(f.unlabeled_markers, 4);
  EXPECT_EQ(f.skeletons, 1);
  EXPECT_EQ(f.assets, parser_.version().has_section_sizes() ? 1 : 0);
  EXPECT_EQ(f.labeled_markers, 6);
  EXPECT_EQ(f.force_plates, 1);
  EXPECT_EQ(f.devices, 1);
  ASSERT_EQ(f.bodies().size(), 3u);
  const nn::RigidBody* base = f.find(1);
  const nn::RigidBody* bottle = f.find(2);
  const nn::RigidBody* ghost = f.find(3);
  ASSERT_TRUE(base && bottle && ghost);
  EXPECT_TRUE(base->tracking_valid());
  EXPECT_TRUE(bottle->tracking_valid());
  EXPECT_FALSE(ghost->tracking_valid());
  EXPECT_FLOAT_EQ(base->position[0], 0.5f);
  EXPECT_FLOAT_EQ(base->position[1], 1.25f);
  EXPECT_FLOAT_EQ(base->position[2], -2.0f);
  EXPECT_FLOAT_EQ(base->mean_error, 0.0004f);
  EXPECT_NEAR(base->orientation[1], std::sin(M_PI / 4), 1e-6);
  EXPECT_DOUBLE_EQ(f.timestamp, 1.0 / 120.0);
  EXPECT_EQ(f.mid_exposure, 83333u);
  EXPECT_EQ(f.data_received, 83333u + 20000u);
  EXPECT_EQ(f.transmit - f.mid_exposure, 50000u);
  EXPECT_EQ(f.timecode, 0x01020304u);
  EXPECT_EQ(f.precision_seconds, parser_.version().major >= 4 ? 1001u : 0u);
  EXPECT_TRUE(f.has_eod);
  // In osprey's axes (Motive's default Y-up): 2 m back along Motive's z is +2 m along y; 1.25 m
  // up; the yaw about Motive's Y is a yaw about z.
  const nn::WorldPose w = nn::to_world(nn::UpAxis::Y, *base);
  EXPECT_NEAR(w.position.y(), 2.0, 1e-6);
  EXPECT_NEAR(w.position.z(), 1.25, 1e-6);
  EXPECT_NEAR(w.orientation[3], std::sin(M_PI / 4), 1e-6);
  EXPECT_NEAR(w.orientation[2], 0.0, 1e-6);
  // The next frame's number follows.
  request("frame");
  ASSERT_EQ(receive(), nn::Kind::Frame);
  EXPECT_EQ(parser_.frame().frame_number, 2);
  EXPECT_EQ(parser_.stats().refused(), 0u);
}

TEST_P(NatNetPeer, SpoiledPacketsAreRefusedAndCounted) {
  connect();
  request("truncated");
  EXPECT_EQ(receive(), nn::Kind::Refused);
  EXPECT_EQ(parser_.stats().truncated, 1u);
  request("cut");
  EXPECT_EQ(receive(), nn::Kind::Refused);
  EXPECT_EQ(parser_.stats().truncated, 2u);
  request("huge");
  EXPECT_EQ(receive(), nn::Kind::Refused);
  EXPECT_EQ(parser_.stats().truncated, 3u);
  request("oversized");
  EXPECT_EQ(receive(), nn::Kind::Refused);
  EXPECT_EQ(parser_.stats().oversized, 1u);
  request("unknown");
  EXPECT_EQ(receive(), nn::Kind::Refused);
  EXPECT_EQ(parser_.stats().unknown_ids, 1u);
  EXPECT_EQ(parser_.stats().frames, 0u);
  request("nonsense");
  EXPECT_EQ(receive(), nn::Kind::Unrecognized);
  // And the stream goes on.
  request("frame");
  ASSERT_EQ(receive(), nn::Kind::Frame);
  EXPECT_EQ(parser_.frame().bodies().size(), 3u);
}

TEST_P(NatNetPeer, EchoComesBackWithTheClientsStamp) {
  send(nn::encode_echo_request(out_, 0xDEADBEEF12345678ull));
  ASSERT_EQ(receive(), nn::Kind::EchoResponse);
  EXPECT_EQ(parser_.echo_client(), 0xDEADBEEF12345678ull);
  EXPECT_GT(parser_.echo_server(), 0u);
}

INSTANTIATE_TEST_SUITE_P(Versions, NatNetPeer,
                         ::testing::Values(Case{"3.0", false}, Case{"3.1", true}, Case{"4.1", true}),
                         [](const auto& param_info) {
                           std::string name = param_info.param.version;
                           for (char& c : name)
                             if (c == '.') c = '_';
                           return "NatNet" + name;
                         });
