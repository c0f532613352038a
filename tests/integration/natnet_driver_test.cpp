// The natnet driver plugin (plugins/natnet/) against the NatNet server emulator plugin
// (plugins/natnet_emulator/) on 127.0.0.1 (unicast), both through the real loader, stepped by hand
// on one clock, with the plant's poses written to the emulator's inputs. The driver connects,
// learns the rigid bodies' ids from MODELDEF and publishes their poses in osprey's world after the
// up-axis conversion, stamped at mid-exposure; a stream that stops is reported stale within
// stale_timeout; a restarted server is connected again. Then the bad inputs: a server URL that does
// not parse, a port that is not an output, no server answering, a rigid body the server does not
// have.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "../support/free_port.hpp"
#include "node_harness.hpp"
#include "osprey/messages/pose.hpp"
#include "osprey/messages/vector.hpp"

using osprey::test::configure_error;
using osprey::test::free_udp_port;
using osprey::test::NodeHarness;

namespace {

#define EXPECT_CONTAINS(text, fragment) EXPECT_NE(std::string(text).find(fragment), std::string::npos) << (text)

constexpr osprey::Time kMs = 1'000'000;

Eigen::Vector4d yaw(double angle) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()));
  return {q.w(), q.x(), q.y(), q.z()};
}

/// The emulator (500 Hz node, 100 Hz mocap) with the plant's poses on its inputs, and the driver
/// (250 Hz) connected to it.
struct Bench {
  Bench(const std::string& emulator_extra, const std::string& driver_extra, std::uint16_t port = 0) {
    start_emulator(emulator_extra, port);
    const std::string params = "{server: 'udp://127.0.0.1:" + std::to_string(emulator_port) +
                               "', bodies: {vehicle: vehicle, object: object}, stale_timeout: 0.1" +
                               (driver_extra.empty() ? "" : ", " + driver_extra) + "}";
    driver.emplace("natnet", params, 250.0);
    vehicle = &driver->reader<osprey::msg::Pose>("vehicle", 4096);
    object = &driver->reader<osprey::msg::Pose>("object", 4096);
    status = &driver->reader<osprey::msg::Vector>("status", 4);
    driver->activate();
  }

  void start_emulator(const std::string& extra, std::uint16_t port) {
    emulator.reset();
    emulator.emplace("natnet_emulator",
                     "{port: " + std::to_string(port) + ", latency: 0.01" +
                         (extra.find("rate:") == std::string::npos ? ", rate: 100" : "") +
                         (extra.empty() ? "" : ", " + extra) + "}",
                     500.0);
    plant_vehicle = &emulator->writer<osprey::msg::Pose>("mocap_pose");
    plant_object = &emulator->writer<osprey::msg::Pose>("object_pose");
    emulator->activate();
    emulator_port = static_cast<std::uint16_t>(emulator->report_int("natnet_port"));
  }

  /// The plant: the vehicle moves along x at 1 m/s (x = t, so a pose tells when it was sampled),
  /// 1 m to the left, 2 m up, yawed 90 deg; the object rests at (3, -1, 0.5), yawed -0.5 rad.
  void publish_plant() {
    osprey::msg::Pose v;
    v.stamp = t;
    v.position = Eigen::Vector3d(osprey::to_seconds(t), 1.0, 2.0);
    v.orientation = yaw(std::numbers::pi / 2);
    plant_vehicle->publish(v);
    if (!with_object) return;
    osprey::msg::Pose o;
    o.stamp = t;
    o.position = Eigen::Vector3d(3.0, -1.0, 0.5);
    o.orientation = yaw(-0.5);
    plant_object->publish(o);
  }

  /// Steps for `seconds`, or until `done` holds.
  bool run(double seconds, const std::function<bool()>& done = {}) {
    const osprey::Time end = t + osprey::from_seconds(seconds);
    while (t < end) {
      for (int k = 0; k < 2; ++k) {
        t += 2 * kMs;
        if (emulator) {
          publish_plant();
          emulator->step(t);
        }
      }
      driver->step(t);
      if (done && done()) return true;
    }
    return false;
  }

  double status_of(std::size_t port) const {
    const auto s = status->latest();
    return s ? s->data.at(port) : -99;
  }

  osprey::Time t = 0;
  bool with_object = true;
  std::optional<NodeHarness> emulator;
  std::uint16_t emulator_port = 0;
  osprey::OutputPort<osprey::msg::Pose>* plant_vehicle = nullptr;
  osprey::OutputPort<osprey::msg::Pose>* plant_object = nullptr;
  std::optional<NodeHarness> driver;
  osprey::InputPort<osprey::msg::Pose>* vehicle = nullptr;
  osprey::InputPort<osprey::msg::Pose>* object = nullptr;
  osprey::InputPort<osprey::msg::Vector>* status = nullptr;
};

struct Stream {
  const char* version;
  const char* up_axis;
  bool connection_info;
};

class NatNetDriverStreams : public ::testing::TestWithParam<Stream> {};

}  // namespace

TEST_P(NatNetDriverStreams, PublishesWorldPosesStampedAtMidExposure) {
  const Stream s = GetParam();
  const std::string axis = std::string("up_axis: ") + s.up_axis;
  Bench b(std::string("version: '") + s.version + "', " + axis + (s.connection_info ? "" : ", connection_info: false"),
          axis + (s.connection_info ? "" : ", server_clock_hz: 10000000"));
  ASSERT_TRUE(b.run(3.0, [&] { return b.status_of(0) == 0 && b.status_of(1) == 0; }))
      << "status " << b.status_of(0) << " " << b.status_of(1);
  b.run(0.5);
  int poses = 0;
  while (const auto p = b.vehicle->take()) {
    ++poses;
    // Sampled at x seconds: the stamp is the mid-exposure (receive time minus the 10 ms the
    // frame says it spent in the server), at most one driver period late.
    const osprey::Time sampled = osprey::from_seconds(p->position.x());
    EXPECT_GE(p->stamp - sampled, -kMs / 10) << p->position.transpose();
    EXPECT_LE(p->stamp - sampled, 4 * kMs + kMs / 10);
    EXPECT_NEAR(p->position.y(), 1.0, 1e-6);
    EXPECT_NEAR(p->position.z(), 2.0, 1e-6);
    EXPECT_TRUE(p->orientation.isApprox(yaw(std::numbers::pi / 2), 1e-6)) << p->orientation.transpose();
  }
  EXPECT_GE(poses, 40);  // 100 Hz for 0.5 s
  const auto o = b.object->latest();
  ASSERT_TRUE(o);
  EXPECT_TRUE(o->position.isApprox(Eigen::Vector3d(3.0, -1.0, 0.5), 1e-6)) << o->position.transpose();
  EXPECT_TRUE(o->orientation.isApprox(yaw(-0.5), 1e-6)) << o->orientation.transpose();
  b.driver->deactivate();
  EXPECT_EQ(b.driver->reports().find("natnet_version")->as_string(), std::string(s.version) + ".0.0");
  EXPECT_EQ(b.driver->report_int("clock_hz"), 10'000'000);
  EXPECT_NEAR(b.driver->reports().find("latency_ms")->as_double(), 10.0, 1e-3);
  EXPECT_EQ(b.driver->report_int("refused"), 0);
}

INSTANTIATE_TEST_SUITE_P(Versions, NatNetDriverStreams,
                         ::testing::Values(Stream{"3.0", "y", false}, Stream{"3.1", "y", true},
                                           Stream{"4.1", "y", true}, Stream{"4.1", "z", true}),
                         [](const auto& param_info) {
                           std::string name =
                               std::string("NatNet") + param_info.param.version + "_" + param_info.param.up_axis + "up";
                           for (char& c : name)
                             if (c == '.') c = '_';
                           return name;
                         });

TEST(NatNetDriver, FramesThatArriveTogetherKeepTheirOwnStamps) {
  // 500 frames/s into a 250 Hz driver: two frames a step, 2 ms apart in the server's clock.
  Bench b("rate: 500", "");
  ASSERT_TRUE(b.run(3.0, [&] { return b.status_of(0) == 0; }));
  while (b.vehicle->take()) {}
  b.run(0.5);
  int poses = 0;
  while (const auto p = b.vehicle->take()) {
    ++poses;
    const osprey::Time sampled = osprey::from_seconds(p->position.x());
    EXPECT_NEAR(static_cast<double>(p->stamp - sampled), 0.0, 1e4) << "stamp " << p->stamp << " sampled " << sampled;
  }
  EXPECT_GE(poses, 240);
}

TEST(NatNetDriver, TheEmulatorsNoiseAndDropoutsAreSeeded) {
  const auto positions = [] {
    Bench b("position_noise: 0.01, orientation_noise: 0.02, dropout: 0.3", "");
    EXPECT_TRUE(b.run(3.0, [&] { return b.status_of(0) == 0; }));
    std::vector<double> ys;
    b.run(5.0);  // about 500 frames: the dropout ratio within 0.1 of 0.3 by 4 sigma
    while (const auto p = b.vehicle->take()) ys.push_back(p->position.y());
    b.emulator->deactivate();
    const auto dropped = b.emulator->report_int("frames_dropped");
    const auto sampled = b.emulator->report_int("frames_sampled");
    EXPECT_GE(b.emulator->report_int("keepalives"), 4);  // one a second from the driver, unicast
    EXPECT_EQ(b.emulator->report_int("connects"), 1);
    EXPECT_NEAR(static_cast<double>(dropped) / static_cast<double>(sampled), 0.3, 0.1);
    return ys;
  };
  const std::vector<double> first = positions();
  ASSERT_GE(first.size(), 40u);
  double sum = 0, square = 0;
  for (double y : first) {
    sum += y - 1.0;
    square += (y - 1.0) * (y - 1.0);
  }
  const double n = static_cast<double>(first.size());
  EXPECT_NEAR(sum / n, 0.0, 0.005);
  EXPECT_NEAR(std::sqrt(square / n), 0.01, 0.004);
  const std::vector<double> second = positions();  // the same seed: the same noise and dropouts
  const std::size_t common = std::min(first.size(), second.size());
  ASSERT_GE(common, 40u);
  // The runs may start streaming a frame apart; compare from the first common value.
  std::size_t offset = 0;
  while (offset < 3 && first[offset] != second[0]) ++offset;
  ASSERT_LT(offset, 3u) << "no common noise sequence";
  for (std::size_t i = 0; i + offset < common && i < 20; ++i) EXPECT_EQ(first[i + offset], second[i]);
}

TEST(NatNetDriver, AStreamThatStopsIsReportedStaleWithinTheTimeout) {
  Bench b("stop_at: 1.0", "");
  ASSERT_TRUE(b.run(1.0, [&] { return b.status_of(0) == 0; }));
  ASSERT_LT(b.t, osprey::from_seconds(1.0));
  b.run(1.0 - osprey::to_seconds(b.t));
  EXPECT_EQ(b.status_of(0), 0);
  // The last frame was sampled before 1.0 s and arrives 10 ms later: stale 0.1 s after that.
  ASSERT_TRUE(b.run(0.5, [&] { return b.status_of(0) == 2; }));
  EXPECT_LE(b.t, osprey::from_seconds(1.0 + 0.01 + 0.1) + 8 * kMs);
  EXPECT_EQ(b.status_of(1), 2);
  while (b.vehicle->take()) {}
  b.run(0.3);
  EXPECT_FALSE(b.vehicle->take());  // nothing published once stale
  bool warned = false;
  for (const auto& w : b.driver->warnings()) warned = warned || w.find("'vehicle' (vehicle)") != std::string::npos;
  EXPECT_TRUE(warned);
  b.driver->deactivate();
  EXPECT_EQ(b.driver->report_int("stale_events"), 2);
}

TEST(NatNetDriver, AnUntrackedBodyIsNotPublishedAndGoesStale) {
  Bench b("", "");
  b.with_object = false;  // the emulator has never seen the object: it streams it untracked
  ASSERT_TRUE(b.run(3.0, [&] { return b.status_of(0) == 0 && b.status_of(1) == 2; }))
      << b.status_of(0) << " " << b.status_of(1);
  EXPECT_FALSE(b.object->latest());
  b.driver->deactivate();
  EXPECT_GT(b.driver->report_int("untracked"), 0);
}

TEST(NatNetDriver, ConnectsAgainAfterTheServerRestarts) {
  const std::uint16_t port = free_udp_port();
  Bench b("", "server_timeout: 0.3", port);
  ASSERT_TRUE(b.run(3.0, [&] { return b.status_of(0) == 0; }));
  b.emulator.reset();  // the server is gone
  ASSERT_TRUE(b.run(1.0, [&] { return b.status_of(0) == 2; }));
  b.run(0.5);
  b.start_emulator("", port);  // and back, on the same port, knowing nothing of the client
  while (b.vehicle->take()) {}
  ASSERT_TRUE(b.run(5.0, [&] { return b.status_of(0) == 0; })) << b.status_of(0);
  EXPECT_TRUE(b.vehicle->take());
  b.driver->deactivate();
  EXPECT_GE(b.driver->report_int("reconnects"), 1);
}

TEST(NatNetDriver, ServerUrlThatDoesNotParse) {
  const std::string e = configure_error("natnet", "{server: 'tcp://127.0.0.1:1510', bodies: {vehicle: base}}");
  EXPECT_CONTAINS(e, "server");
  EXPECT_CONTAINS(e, "udp://HOST:PORT");
  const std::string port = configure_error("natnet", "{server: 'udp://127.0.0.1:0', bodies: {vehicle: base}}");
  EXPECT_CONTAINS(port, "port '0'");
  const std::string host = configure_error("natnet", "{server: 'udp://motive.local:1510', bodies: {vehicle: base}}");
  EXPECT_CONTAINS(host, "not a numeric IPv4 address");
}

TEST(NatNetDriver, BodiesNameOnlyItsPorts) {
  const std::string e = configure_error("natnet", "{bodies: {drone: base}}");
  EXPECT_CONTAINS(e, "no output port 'drone'");
  EXPECT_CONTAINS(e, "vehicle and object");
  EXPECT_CONTAINS(configure_error("natnet", "{bodies: {}}"), "empty");
  EXPECT_CONTAINS(configure_error("natnet", "{bodies: {vehicle: base}, multicast_group: '239.255.42.99'}"),
                  "multicast_interface");
}

TEST(NatNetDriver, NoServerAnsweringIsAnErrorNamingItWithinTheTimeout) {
  const std::uint16_t port = free_udp_port();
  NodeHarness driver("natnet",
                     "{server: 'udp://127.0.0.1:" + std::to_string(port) +
                         "', bodies: {vehicle: base}, connect_timeout: 0.2, retry_period: 0.05}",
                     250.0);
  auto& status = driver.reader<osprey::msg::Vector>("status", 4);
  driver.activate();
  osprey::Time t = 0;
  for (; t < osprey::from_seconds(0.3) && driver.warnings().empty(); t += 4 * kMs) driver.step(t);
  ASSERT_EQ(driver.warnings().size(), 1u);
  EXPECT_LE(t, osprey::from_seconds(0.2) + 8 * kMs);
  EXPECT_CONTAINS(driver.warnings()[0], "no SERVERINFO from NatNet server udp://127.0.0.1:" + std::to_string(port));
  EXPECT_EQ(status.latest()->data[0], 3);   // connecting
  EXPECT_EQ(status.latest()->data[1], -1);  // unmapped
  driver.deactivate();
  EXPECT_CONTAINS(driver.reports().find("connect_error")->as_string(), "no SERVERINFO");
}

TEST(NatNetDriver, ARigidBodyTheServerDoesNotHaveIsAnErrorListingTheOnesItHas) {
  Bench b("", "");
  NodeHarness driver(
      "natnet",
      "{server: 'udp://127.0.0.1:" + std::to_string(b.emulator_port) + "', bodies: {vehicle: vehicle, object: bottle}}",
      250.0);
  driver.activate();
  std::string error;
  for (osprey::Time t = 0; t < osprey::from_seconds(3.0) && error.empty(); t += 4 * kMs) {
    b.emulator->step(t);
    try {
      driver.step(t);
    } catch (const osprey::InputError& e) {
      error = e.what();
    }
  }
  EXPECT_CONTAINS(error, "bodies.object");
  EXPECT_CONTAINS(error, "no rigid body 'bottle'");
  EXPECT_CONTAINS(error, "its rigid bodies: vehicle, object");
}
