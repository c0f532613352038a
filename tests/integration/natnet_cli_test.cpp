// osprey natnet listen against the NatNet server in Python (tests/peers/natnet/) on 127.0.0.1, for
// a 4.1 and a 3.0 stream, and its failures: no server answering (exit 1 within the timeout, naming
// the server), a URL that does not parse (exit 2).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "../dds/child_process.hpp"
#include "../support/cli.hpp"
#include "osprey/transport/udp.hpp"

using osprey::test::run_cli;
using namespace std::chrono_literals;

namespace {

#define EXPECT_CONTAINS(text, fragment) EXPECT_NE(std::string(text).find(fragment), std::string::npos) << (text)

class NatNetCli : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    if (::access("/usr/bin/python3", X_OK) != 0) GTEST_SKIP() << "python3 is not installed";
    const std::string script = (osprey::test::source_dir() / "tests/peers/natnet/natnet_server.py").string();
    peer_ = std::make_unique<osprey::test::ChildProcess>(
        std::vector<std::string>{"/usr/bin/python3", script, "--version", GetParam(), "--rate", "100"});
    const auto line = peer_->read_line(10s);
    ASSERT_TRUE(line && line->rfind("PORT ", 0) == 0) << (line ? *line : "no line from natnet_server.py");
    url_ = "udp://127.0.0.1:" + line->substr(5);
  }
  std::vector<nlohmann::json> lines(const std::string& output) {
    std::vector<nlohmann::json> out;
    std::istringstream in(output);
    for (std::string l; std::getline(in, l);)
      if (!l.empty() && l[0] == '{') out.push_back(nlohmann::json::parse(l));
    return out;
  }
  std::unique_ptr<osprey::test::ChildProcess> peer_;
  std::string url_;
};

}  // namespace

TEST_P(NatNetCli, ListenPrintsTheRigidBodiesInTheWorldFrame) {
  const auto r = run_cli("natnet listen " + url_ + " --count 3 --timeout 10");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_CONTAINS(r.output, std::string("connected: Motive 3.1, NatNet ") + GetParam());
  EXPECT_CONTAINS(r.output, "rigid bodies: base (1) bottle (2) ghost (3)");
  const auto j = lines(r.output);
  ASSERT_EQ(j.size(), 9u) << r.output;  // 3 frames x 3 rigid bodies
  const nlohmann::json& base = j[0];
  EXPECT_EQ(base["name"], "base");
  EXPECT_EQ(base["id"], 1);
  EXPECT_EQ(base["tracked"], true);
  // Motive (0.5, 1.25, -2.0) Y-up -> (0.5, 2.0, 1.25) z-up; the yaw about Motive's Y about z.
  EXPECT_NEAR(base["position"][1].get<double>(), 2.0, 1e-6);
  EXPECT_NEAR(base["position"][2].get<double>(), 1.25, 1e-6);
  EXPECT_NEAR(base["orientation"][3].get<double>(), std::sin(M_PI / 4), 1e-6);
  // 5 ms (transmit - mid-exposure) at the server's 10 MHz clock.
  EXPECT_NEAR(base["latency_ms"].get<double>(), 5.0, 1e-9);
  EXPECT_EQ(j[2]["name"], "ghost");
  EXPECT_EQ(j[2]["tracked"], false);
  // --up-axis z: the stream's axes as they are.
  const auto z = run_cli("natnet listen " + url_ + " --count 1 --timeout 10 --up-axis z");
  ASSERT_EQ(z.exit_code, 0) << z.output;
  const auto jz = lines(z.output);
  ASSERT_FALSE(jz.empty());
  EXPECT_NEAR(jz[0]["position"][1].get<double>(), 1.25, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Versions, NatNetCli, ::testing::Values("3.0", "4.1"), [](const auto& param_info) {
  return std::string("NatNet") + (std::string(param_info.param) == "3.0" ? "3_0" : "4_1");
});

TEST(NatNetCliErrors, NoServerAnsweringIsExit1WithinTheTimeoutNamingIt) {
  const osprey::transport::UdpTransport silent("udp://127.0.0.1:0");  // a port nobody answers on while the test runs
  const std::string url = "udp://127.0.0.1:" + std::to_string(silent.local_port());
  const auto start = std::chrono::steady_clock::now();
  const auto r = run_cli("natnet listen " + url + " --timeout 0.5");
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_CONTAINS(r.output, "no SERVERINFO from NatNet server " + url + " within 0.5 s");
  EXPECT_LT(took, 5.0);
}

TEST(NatNetCliErrors, AUrlThatDoesNotParseIsExit2) {
  auto r = run_cli("natnet listen tcp://127.0.0.1:1510");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_CONTAINS(r.output, "NatNet server URL 'tcp://127.0.0.1:1510': it does not start with udp://");
  r = run_cli("natnet listen udp://127.0.0.1:1510 --up-axis x");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = run_cli("natnet listen udp://127.0.0.1:1510 --multicast-group 239.255.42.99");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_CONTAINS(r.output, "multicast_interface");
}
