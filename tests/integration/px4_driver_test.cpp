// The px4 driver plugin (plugins/px4/) through the real loader, against a scripted PX4 on a thread
// over UDP on 127.0.0.1: it connects, engages OFFBOARD and arms on its own (engage: auto) once the
// setpoints have streamed, publishes telemetry on osprey's clock, and reports the link's loss when
// the autopilot goes quiet. Then the bad inputs: URL, rates, signing key, device, port in use.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "../support/autopilot_peer.hpp"
#include "node_harness.hpp"
#include "osprey/mavlink/px4.hpp"
#include "osprey/messages/attitude_setpoint.hpp"
#include "osprey/messages/autopilot.hpp"
#include "osprey/messages/imu.hpp"
#include "osprey/transport/udp.hpp"

namespace px4 = osprey::mavlink::px4;
using osprey::msg::VehicleStatus;
using osprey::test::configure_error;
using osprey::test::NodeHarness;
using osprey::testing::AutopilotPeer;
using Clock = std::chrono::steady_clock;

namespace {

#define EXPECT_CONTAINS(text, fragment) EXPECT_NE(std::string(text).find(fragment), std::string::npos) << (text)

/// Steps `node` in real time at about 250 Hz, publishing a hover setpoint each step, until `done`
/// holds or `timeout` passes; returns whether `done` held.
bool step_until(NodeHarness& node, osprey::OutputPort<osprey::msg::VehicleAttitudeSetpoint>& setpoints,
                Clock::time_point start, std::chrono::seconds timeout, const std::function<bool()>& done) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    const osprey::Time t = std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count();
    osprey::msg::VehicleAttitudeSetpoint sp;
    sp.stamp = t;
    sp.thrust = 0.4;
    setpoints.publish(sp);
    node.step(t);
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(4));  // the step rate, not a synchronisation
  }
  return false;
}

TEST(Px4Driver, OverUdpEngagesPublishesAndReportsTheLinkLoss) {
  AutopilotPeer peer;
  peer.start();
  NodeHarness node("px4", "{url: '" + peer.driver_url() + "', engage: auto, heartbeat_timeout: 2.0}");
  auto& setpoints = node.writer<osprey::msg::VehicleAttitudeSetpoint>("attitude_setpoint");
  auto& status = node.reader<VehicleStatus>("autopilot", 4);
  auto& imu = node.reader<osprey::msg::Imu>("imu", 4);
  auto& battery = node.reader<osprey::msg::VehicleBattery>("battery", 4);
  node.activate();
  const auto start = Clock::now();
  const auto state = [&] {
    const auto s = status.latest();
    return s ? s->engage_state : -1;
  };
  ASSERT_TRUE(step_until(node, setpoints, start, std::chrono::seconds(20),
                         [&] { return state() == VehicleStatus::kEngaged && imu.latest() && battery.latest(); }))
      << "engage state " << state();
  const auto s = status.latest();
  EXPECT_TRUE(s->connected);
  EXPECT_TRUE(s->armed);
  EXPECT_TRUE(s->offboard);
  EXPECT_EQ(s->custom_mode, px4::custom_mode(px4::MainMode::Offboard));
  EXPECT_TRUE(s->clock_synced);
  EXPECT_NEAR(s->clock_offset_s, 0.0, 0.5);  // the peer's clock started with the test, the driver's too
  EXPECT_NEAR(imu.latest()->linear_acceleration.z(), 9.81, 1e-5);
  EXPECT_LE(imu.latest()->stamp, s->stamp);  // osprey's clock, not later than now
  EXPECT_NEAR(battery.latest()->voltage_v, 16.2, 1e-9);
  EXPECT_NEAR(battery.latest()->remaining, 0.87, 1e-9);

  // The autopilot goes quiet: the loss is reported within the heartbeat timeout (2 s), plus margin.
  peer.stop();
  const auto quiet = Clock::now();
  ASSERT_TRUE(step_until(node, setpoints, start, std::chrono::seconds(10), [&] {
    const auto st = status.latest();
    return st && !st->connected;
  }));
  EXPECT_LT(Clock::now() - quiet, std::chrono::seconds(5));
  EXPECT_EQ(status.latest()->engage_state, VehicleStatus::kDisengaged);
  EXPECT_EQ(status.latest()->link_losses, 1);
  node.deactivate();
  EXPECT_GT(node.report_int("setpoints_sent"), 250);
  EXPECT_GE(node.report_int("commands_sent"), 8);  // 6 rates, OFFBOARD, ARM
  EXPECT_EQ(node.report_int("commands_refused"), 0);
  EXPECT_EQ(node.report_int("link_losses"), 1);
  EXPECT_EQ(node.report_int("bad_crc"), 0);
  EXPECT_GT(node.report_int("frames_received"), 10);  // from its first HEARTBEAT on
  bool logged = false;
  for (const auto& w : node.warnings()) logged |= w.find("link to the autopilot lost") != std::string::npos;
  EXPECT_TRUE(logged);

  // Every SET_ATTITUDE_TARGET the peer received was a finite, addressed setpoint.
  const auto sent = peer.autopilot().all<osprey::mavlink::SetAttitudeTarget>();
  ASSERT_FALSE(sent.empty());
  EXPECT_FLOAT_EQ(sent.back().thrust, 0.4f);
  EXPECT_EQ(sent.back().target_system, 1);
}

TEST(Px4Driver, ARefusedArmIsReportedWithItsCodeAndText) {
  AutopilotPeer peer;
  peer.start([](osprey::testing::ScriptedAutopilot& ap) {
    ap.scripts[px4::kCmdComponentArmDisarm] = {0, static_cast<std::uint8_t>(px4::Result::TemporarilyRejected),
                                               "Arming denied: not in a safe state", false};
  });
  NodeHarness node("px4", "{url: '" + peer.driver_url() + "', engage: command}");
  auto& setpoints = node.writer<osprey::msg::VehicleAttitudeSetpoint>("attitude_setpoint");
  auto& commands = node.writer<osprey::msg::VehicleCommand>("command");
  auto& status = node.reader<VehicleStatus>("autopilot", 4);
  node.activate();
  const auto start = Clock::now();
  osprey::msg::VehicleCommand engage;
  engage.command = osprey::msg::VehicleCommand::kEngage;
  commands.publish(engage);
  ASSERT_TRUE(step_until(node, setpoints, start, std::chrono::seconds(20), [&] {
    const auto s = status.latest();
    return s && s->engage_state == VehicleStatus::kFailed && !node.warnings().empty();
  }));
  EXPECT_EQ(status.latest()->last_command, px4::kCmdComponentArmDisarm);
  EXPECT_EQ(status.latest()->last_result, 1);
  // The text may follow the ACK: step on until it is logged, or the grace period is over.
  step_until(node, setpoints, start, std::chrono::seconds(2), [&] {
    for (const auto& w : node.warnings())
      if (w.find("COMPONENT_ARM_DISARM") != std::string::npos) return true;
    return false;
  });
  peer.stop();
  node.deactivate();
  const osprey::Value* refusal = node.reports().find("last_refusal");
  ASSERT_NE(refusal, nullptr);
  EXPECT_EQ(refusal->as_string(), "COMPONENT_ARM_DISARM: TEMPORARILY_REJECTED (Arming denied: not in a safe state)");
  EXPECT_EQ(node.report_int("commands_refused"), 1);
}

TEST(Px4Driver, AnAutopilotThatNeverAnswersLeavesEveryStepShortAndIsReported) {
  osprey::transport::UdpTransport silent("udp://127.0.0.1:0");  // bound, never answers
  NodeHarness node(
      "px4", "{url: 'udp://127.0.0.1:0?remote=127.0.0.1:" + std::to_string(silent.local_port()) + "', engage: auto}");
  auto& setpoints = node.writer<osprey::msg::VehicleAttitudeSetpoint>("attitude_setpoint");
  auto& status = node.reader<VehicleStatus>("autopilot", 4);
  node.activate();
  const auto start = Clock::now();
  Clock::duration longest{};
  auto last = Clock::now();
  step_until(node, setpoints, start, std::chrono::seconds(3), [&] {
    const auto now = Clock::now();
    longest = std::max(longest, now - last - std::chrono::milliseconds(4));
    last = now;
    return false;
  });
  // Nothing waited for the autopilot: no step took long (generous, for a loaded machine).
  EXPECT_LT(longest, std::chrono::milliseconds(200));
  const auto s = status.latest();
  ASSERT_TRUE(s);
  EXPECT_FALSE(s->connected);
  EXPECT_EQ(s->heartbeat_age_s, -1.0);
  EXPECT_EQ(s->engage_state, VehicleStatus::kStreaming);  // waits for a link to engage on
  // A clear error within the heartbeat timeout (1.5 s), once, naming the URL and what to check.
  std::size_t said = 0;
  for (const auto& w : node.warnings())
    if (w.find("no HEARTBEAT from an autopilot on udp://127.0.0.1:0?remote=127.0.0.1:") != std::string::npos) {
      ++said;
      EXPECT_CONTAINS(w, "within 1.5 s");
      EXPECT_CONTAINS(w, "remote port");
    }
  EXPECT_EQ(said, 1u);
  node.deactivate();
  EXPECT_EQ(node.report_int("commands_sent"), 0);  // no command goes to nobody
  EXPECT_GE(node.report_int("frames_sent"), 3);    // the companion HEARTBEAT, 1 Hz
  EXPECT_GT(node.report_int("setpoints_sent"), 100);
}

TEST(Px4Driver, BadParametersAreInputErrorsNamingTheField) {
  EXPECT_CONTAINS(configure_error("px4", "{url: 'tcp://127.0.0.1:5760'}"), "url 'tcp://127.0.0.1:5760' is neither");
  EXPECT_CONTAINS(configure_error("px4", "{url: 'udp://127.0.0.1'}"), "udp://127.0.0.1");
  EXPECT_CONTAINS(configure_error("px4", "{url: 'serial:///dev/ttyACM0:123'}"), "123");
  EXPECT_CONTAINS(configure_error("px4", "{url: 'udp://127.0.0.1:99999'}"),
                  "port '99999' is not a number from 0 to 65535");
  EXPECT_CONTAINS(configure_error("px4", "{url: 'udp://127.0.0.1:0?remote=px4.local:14580'}"),
                  "host 'px4.local' is not a numeric IPv4 address");
  EXPECT_CONTAINS(configure_error("px4", "{url: 'serial:///dev/ttyACM0'}"), "serial:///dev/ttyACM0");
  EXPECT_CONTAINS(configure_error("px4", "{url: ''}"), "is neither");
  const std::string rates = configure_error("px4", "{url: 'udp://127.0.0.1:0', rates: {HIGHRES_IMUU: 100}}");
  EXPECT_CONTAINS(rates, "rates: 'HIGHRES_IMUU' is not a MAVLink message osprey knows");
  EXPECT_CONTAINS(rates, "HIGHRES_IMU");
  EXPECT_CONTAINS(configure_error("px4", "{url: 'udp://127.0.0.1:0', rates: {SYS_STATUS: -1}}"),
                  "rates.SYS_STATUS: expected a rate in [0, 1000] Hz");
  EXPECT_CONTAINS(configure_error("px4", "{url: 'udp://127.0.0.1:0', signing_key: /nonexistent/link.key}"),
                  "signing_key: ");
  EXPECT_CONTAINS(configure_error("px4", "{url: 'udp://127.0.0.1:0', engage: always}"), "always");
  EXPECT_EQ(configure_error("px4", "{url: 'udp://127.0.0.1:0', rates: {HIGHRES_IMU: 250, ODOMETRY: 0}}"), "");
}

TEST(Px4Driver, ADeviceThatCannotBeOpenedIsAnInputErrorAtActivation) {
  const auto activate_error = [](const std::string& url) -> std::string {
    NodeHarness node("px4", "{url: '" + url + "'}");
    try {
      node.activate();
    } catch (const osprey::InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_CONTAINS(activate_error("serial:///dev/osprey-no-such-autopilot:921600"), "/dev/osprey-no-such-autopilot");
  osprey::transport::UdpTransport taken("udp://127.0.0.1:0");
  EXPECT_CONTAINS(activate_error("udp://127.0.0.1:" + std::to_string(taken.local_port())),
                  std::to_string(taken.local_port()));
  // A path that is not a serial port (a regular file): said so, not a crash or a hang.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("osprey-px4-driver-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "ttyNOT";
  std::ofstream(file) << "not a tty\n";
  EXPECT_CONTAINS(activate_error("serial://" + file.string() + ":57600"), "is not a serial device");
  // A device the user may not open (mode 000): permission denied, with the dialout group hint.
  std::filesystem::permissions(file, std::filesystem::perms::none);
  if (::geteuid() != 0) {  // root opens it anyway
    const std::string denied = activate_error("serial://" + file.string() + ":57600");
    EXPECT_CONTAINS(denied, "permission denied opening serial device '" + file.string() + "'");
    EXPECT_CONTAINS(denied, "dialout");
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
