// osprey px4 status / listen against a scripted PX4 on UDP 127.0.0.1 (tests/support/autopilot_peer.hpp),
// and their bad inputs: a URL that does not parse, an unknown device, a missing key file, and an
// autopilot that never answers (a clear error within --timeout, exit 1, not a hang).
#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "../support/autopilot_peer.hpp"
#include "../support/cli.hpp"
#include "osprey/transport/udp.hpp"

using osprey::test::run_cli;
using osprey::testing::AutopilotPeer;
using Clock = std::chrono::steady_clock;

namespace {

#define EXPECT_CONTAINS(text, fragment) EXPECT_NE(std::string(text).find(fragment), std::string::npos) << (text)

/// A URL whose remote is a bound socket that never answers.
struct SilentPeer {
  osprey::transport::UdpTransport socket{"udp://127.0.0.1:0"};
  std::string url() const { return "udp://127.0.0.1:0?remote=127.0.0.1:" + std::to_string(socket.local_port()); }
};

TEST(Px4Cli, StatusPrintsIdentityModeArmedBatteryAndRates) {
  AutopilotPeer peer;
  peer.start();
  const auto r = run_cli("px4 status '" + peer.driver_url() + "' --timeout 10 --window 1");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_CONTAINS(r.output, "autopilot  system 1, component 1: PX4 (MAV_AUTOPILOT 12), QUADROTOR (2)");
  EXPECT_CONTAINS(r.output, "mode       POSCTL");
  EXPECT_CONTAINS(r.output, "armed      no");
  EXPECT_CONTAINS(r.output, "state      STANDBY");
  EXPECT_CONTAINS(r.output, "landed     ON_GROUND");
  EXPECT_CONTAINS(r.output, "battery    16.20 V, 3.10 A, 87 %");
  EXPECT_CONTAINS(r.output, "clock      offset");
  EXPECT_CONTAINS(r.output, "HIGHRES_IMU");
  EXPECT_CONTAINS(r.output, "ATTITUDE_QUATERNION");
  EXPECT_CONTAINS(r.output, "0 bad CRC");
  peer.stop();
  // The status command changes nothing on the vehicle: no command sent.
  EXPECT_TRUE(peer.autopilot().all<osprey::mavlink::CommandLong>().empty());
}

TEST(Px4Cli, StatusWithNoAutopilotFailsWithinTheTimeout) {
  SilentPeer silent;
  const auto t0 = Clock::now();
  const auto r = run_cli("px4 status '" + silent.url() + "' --timeout 1");
  const auto took = Clock::now() - t0;
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_CONTAINS(r.output, "error: no HEARTBEAT from an autopilot on udp://127.0.0.1:0?remote=127.0.0.1:");
  EXPECT_CONTAINS(r.output, "within 1 s");
  EXPECT_LT(took, std::chrono::seconds(10));
}

TEST(Px4Cli, ListenPrintsDecodedMessagesAsJsonLines) {
  AutopilotPeer peer;
  peer.start();
  const auto r = run_cli("px4 listen '" + peer.driver_url() + "' --count 300 --timeout 10");
  peer.stop();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::istringstream lines(r.output);
  std::string line;
  int n = 0;
  bool heartbeat = false, imu = false;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);  // every line is JSON
    ++n;
    EXPECT_EQ(j["sys"], 1);
    if (j["msg"] == "HEARTBEAT") {
      heartbeat = true;
      EXPECT_EQ(j["fields"]["autopilot"], 12);
      EXPECT_EQ(j["fields"]["custom_mode"], 3 << 16);
    }
    if (j["msg"] == "HIGHRES_IMU") {
      imu = true;
      EXPECT_NEAR(j["fields"]["zacc"].get<double>(), -9.81, 1e-5);
    }
  }
  EXPECT_EQ(n, 300);  // 1.5 s of telemetry: a HEARTBEAT among them
  EXPECT_TRUE(heartbeat);
  EXPECT_TRUE(imu);
}

TEST(Px4Cli, ListenWithNothingArrivingFailsWithinTheTimeout) {
  SilentPeer silent;
  const auto t0 = Clock::now();
  const auto r = run_cli("px4 listen '" + silent.url() + "' --timeout 1");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_CONTAINS(r.output, "error: no MAVLink frame on udp://127.0.0.1:0");
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(10));
}

TEST(Px4Cli, BadInputIsExitCode2NamingWhatIsWrong) {
  auto r = run_cli("px4 status 'tcp://127.0.0.1:5760' --timeout 1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_CONTAINS(r.output, "tcp://127.0.0.1:5760");
  r = run_cli("px4 status 'serial:///dev/osprey-no-such-autopilot:921600' --timeout 1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_CONTAINS(r.output, "/dev/osprey-no-such-autopilot");
  r = run_cli("px4 listen 'udp://127.0.0.1:0' --timeout 1 --signing-key /nonexistent/link.key");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_CONTAINS(r.output, "/nonexistent/link.key");
  r = run_cli("px4 status 'udp://127.0.0.1:0' --timeout nan");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_CONTAINS(r.output, "--timeout");
  osprey::transport::UdpTransport taken("udp://127.0.0.1:0");
  r = run_cli("px4 status 'udp://127.0.0.1:" + std::to_string(taken.local_port()) + "' --timeout 1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_CONTAINS(r.output, std::to_string(taken.local_port()));
}

}  // namespace
