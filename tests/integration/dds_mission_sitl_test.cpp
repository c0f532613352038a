// Software in the loop (issue 14): the flight graph against the simulated vehicle, two `osprey
// run --process` children in real time on loopback (configs/graphs/sitl_pick_and_place.yaml). The
// flight process's px4 driver talks MAVLink over UDP to the vehicle process's PX4 emulator, which
// flies the MuJoCo plant with its own attitude loop on the flight's SET_ATTITUDE_TARGET; motion
// capture, joints and gripper cross over DDS. The pick-and-place succeeds from the ground (engage,
// take off, grasp, place, PX4's landing); a flight process killed mid-flight leaves the vehicle
// holding in PX4's offboard-loss failsafe; a refused arm aborts on the ground with PX4's reason; an
// overloaded gripper servo aborts the mission and PX4 lands. About 25, 15, 6 and 20 s real time.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Core>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "../dds/dds_test_support.hpp"
#include "../dds/deployed_mission.hpp"
#include "../support/free_port.hpp"

namespace osprey::test {
namespace {

using namespace std::chrono_literals;

constexpr std::uint32_t kDomainSitl = 128;  // beside tests/dds/dds_test_support.hpp's domains
const std::string kSitlGraph = std::string(OSPREY_SOURCE_DIR) + "/configs/graphs/sitl_pick_and_place.yaml";

/// The deployment's environment: its own DDS vehicle id, the two MAVLink ports and the folder of
/// the servo bus's pty link (`dir`).
std::vector<std::string> sitl_env(const std::string& name, const std::filesystem::path& dir) {
  const int driver = free_udp_port(), emulator = free_udp_port();
  std::vector<std::string> env = deploy_env(kDomainSitl, unique_vehicle(name));
  env.push_back("OSPREY_SITL_DIR=" + (dir / "sitl").string());
  env.push_back("OSPREY_NATNET_PORT=" + std::to_string(free_udp_port()));
  env.push_back("OSPREY_PX4_URL=udp://127.0.0.1:" + std::to_string(driver));
  env.push_back("OSPREY_PX4_EMULATOR_URL=udp://127.0.0.1:" + std::to_string(emulator) +
                "?remote=127.0.0.1:" + std::to_string(driver));
  return env;
}

/// The vehicle's process, and once its servo bus is up (the flight's driver opens it at
/// activation), the flight's.
struct Sitl {
  /// `extra`: arguments of both processes; `vehicle_extra`: of the vehicle's only (its faults).
  Sitl(const std::string& name, const std::vector<std::string>& extra = {},
       const std::vector<std::string>& vehicle_extra = {})
      : env(sitl_env(name, dir.path())), vehicle("vehicle", env, concat(extra, vehicle_extra), {}, kSitlGraph) {
    const auto link = dir.path() / "sitl" / "servos";
    const auto deadline = std::chrono::steady_clock::now() + 30s;
    while (!std::filesystem::is_symlink(link) && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(20ms);
    flight = std::make_unique<DeployedProcess>("flight", env, extra, std::vector<std::string>{}, kSitlGraph);
  }
  static std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  }
  TempDir dir;
  std::vector<std::string> env;
  DeployedProcess vehicle;
  std::unique_ptr<DeployedProcess> flight;
};

TEST(SitlPickAndPlace, TheFlightGraphPicksAndPlacesThroughTheAutopilotEmulator) {
  if (kSanitizedBuild) GTEST_SKIP() << kRealTimeUnderSanitizers;
  Sitl sitl("sitl");
  DeployedProcess& vehicle = sitl.vehicle;
  DeployedProcess& flight = *sitl.flight;
  ASSERT_EQ(flight.wait(90s), 0) << flight.log() << vehicle.log();
  ASSERT_EQ(vehicle.wait(30s), 0) << vehicle.log();
  const auto f = flight.summary(), v = vehicle.summary();
  EXPECT_EQ(f["success"], true) << f.dump(2);
  EXPECT_EQ(f["stop_reason"], "mission: mission complete");
  EXPECT_EQ(f["grasped"], true);
  EXPECT_EQ(f["placed"], true);
  EXPECT_LT(f["tip_error_at_grasp_m"].get<double>(), 0.015);  // the mission's grasp tolerance
  EXPECT_LT(f["placement_error_m"].get<double>(), 0.05);
  EXPECT_LT(f["max_tilt_deg"].get<double>(), 30.0);
  EXPECT_EQ(f["autopilot_link_losses"], 0);
  EXPECT_LT(std::abs(f["autopilot_clock_offset_s"].get<double>()), 0.05) << "one machine, one clock";
  // The engagement and the landing went through PX4's offboard state machine, in this order.
  const std::string log = flight.log();
  const std::size_t engaged = log.find("offboard: engaged (armed, OFFBOARD)");
  const std::size_t take_off = log.find("phase wait -> take_off");
  const std::size_t landing = log.find("handing over to the autopilot's landing (NAV_LAND)");
  const std::size_t landed = log.find("the autopilot landed and disarmed");
  ASSERT_NE(engaged, std::string::npos) << log;
  ASSERT_NE(landed, std::string::npos) << log;
  EXPECT_LT(engaged, take_off);
  EXPECT_LT(take_off, landing);
  EXPECT_LT(landing, landed);
  // The vehicle: landed and disarmed by PX4's land detector, no failsafe, the object on the pad.
  EXPECT_EQ(v["stop_reason"], "autopilot: px4_emulator: the vehicle landed and disarmed after its flight") << v.dump(2);
  EXPECT_EQ(v["armed"], false);
  EXPECT_EQ(v["landed_state"], "ON_GROUND");
  EXPECT_EQ(v["failsafes"], 0);
  EXPECT_EQ(v["object_held"], false);
  EXPECT_LT(v["object_distance_to_place"].get<double>(), 0.05);
  EXPECT_NE(vehicle.log().find("STATUSTEXT: Landing detected"), std::string::npos) << vehicle.log();
}

TEST(SitlPickAndPlace, TheVehicleHoldsWhenTheFlightProcessIsKilled) {
  if (kSanitizedBuild) GTEST_SKIP() << kRealTimeUnderSanitizers;
  Sitl sitl("sitl_kill");
  DeployedProcess& vehicle = sitl.vehicle;
  DeployedProcess& flight = *sitl.flight;
  // In the air at the cruise height, on its way to the object: the companion dies (no shutdown).
  ASSERT_TRUE(flight.wait_for_log("phase take_off -> approach", 60s)) << flight.log() << vehicle.log();
  flight.child->kill_hard();
  // PX4 leaves OFFBOARD after COM_OF_LOSS_T (1 s) without setpoints and holds (AUTO.LOITER).
  ASSERT_TRUE(vehicle.wait_for_log("STATUSTEXT: Failsafe: offboard signal lost, holding", 10s)) << vehicle.log();
  std::this_thread::sleep_for(3s);  // the hold itself: it must not drift off or come down
  vehicle.child->signal(SIGINT);
  EXPECT_EQ(vehicle.wait(20s), 128 + SIGINT) << vehicle.log();
  const auto v = vehicle.summary();
  EXPECT_EQ(v["final_mode"], "AUTO.LOITER") << v.dump(2);
  EXPECT_EQ(v["armed"], true);
  EXPECT_EQ(v["landed_state"], "IN_AIR");
  EXPECT_EQ(v["failsafes"], 1);
  // The hold: from a second after the failsafe (PX4 brakes from the approach's speed) to the end,
  // the vehicle stays where it stopped, in the air (the plant's truth, recorded by the vehicle).
  const std::string log = vehicle.log();
  const std::size_t failsafe = log.find("STATUSTEXT: Failsafe: offboard signal lost, holding");
  const std::size_t stamp = log.rfind("t=", failsafe);
  ASSERT_NE(stamp, std::string::npos) << log;
  const double t_failsafe = std::stod(log.substr(stamp + 2));
  Eigen::Vector3d low = Eigen::Vector3d::Constant(1e9), high = Eigen::Vector3d::Constant(-1e9);
  int held = 0;
  for (const std::vector<double>& row : vehicle.csv("plant.truth_state")) {
    if (row.size() < 4 || row[0] * 1e-9 < t_failsafe + 1.0) continue;
    const Eigen::Vector3d p(row[1], row[2], row[3]);
    low = low.cwiseMin(p);
    high = high.cwiseMax(p);
    ++held;
  }
  ASSERT_GT(held, 500) << "the hold was recorded for less than a second";
  EXPECT_LT((high - low).maxCoeff(), 0.2) << "drifted: from " << low.transpose() << " to " << high.transpose();
  EXPECT_GT(low.z(), 0.6) << "came down";
  // The vehicle's process noticed the companion go (its DDS link) and kept flying.
  EXPECT_EQ(v["link"]["flight"]["state"], "lost") << v.dump(2);
}

// PX4 refuses to arm (the emulator's refuse_arm: a pre-arm check failing): the mission never takes
// off, and says why, with PX4's result code; the driver's log has PX4's own words.
TEST(SitlPickAndPlace, ARefusedArmAbortsTheMissionOnTheGroundWithPx4sReason) {
  if (kSanitizedBuild) GTEST_SKIP() << kRealTimeUnderSanitizers;
  Sitl sitl("sitl_refused", {"--set", "autopilot.refuse_arm=\"Preflight Fail: Accel uncalibrated\""});
  DeployedProcess& vehicle = sitl.vehicle;
  DeployedProcess& flight = *sitl.flight;
  EXPECT_EQ(flight.wait(60s), 1) << flight.log() << vehicle.log();
  vehicle.child->signal(SIGINT);
  EXPECT_EQ(vehicle.wait(20s), 128 + SIGINT) << vehicle.log();
  const auto f = flight.summary(), v = vehicle.summary();
  EXPECT_EQ(f["success"], false) << f.dump(2);
  EXPECT_EQ(f["aborted_in"], "wait") << f.dump(2);
  EXPECT_NE(f["abort_reason"].get<std::string>().find("command 400 refused with MAV_RESULT 2"), std::string::npos)
      << f.dump(2);
  EXPECT_NE(flight.log().find("Arming denied: Preflight Fail: Accel uncalibrated"), std::string::npos) << flight.log();
  EXPECT_EQ(flight.log().find("phase wait -> take_off"), std::string::npos) << flight.log();
  EXPECT_EQ(v["armed"], false) << v.dump(2);
  EXPECT_EQ(v["landed_state"], "ON_GROUND");
  ASSERT_TRUE(v["final_position"].is_array()) << v.dump(2);
  EXPECT_LT(v["final_position"][2].get<double>(), 0.2) << "it never left the ground";
}

// The gripper's servo overloads in flight (the servo-bus emulator's fault: Hardware Error Status
// 0x20, the alert bit, torque off): the driver reports it failed, the mission aborts with the
// servo and the error, hovers, and PX4 lands the vehicle.
TEST(SitlPickAndPlace, AGripperServoOverloadAbortsTheMissionAndTheAutopilotLands) {
  if (kSanitizedBuild) GTEST_SKIP() << kRealTimeUnderSanitizers;
  Sitl sitl("sitl_overload", {"--set", "servo_bus.overload_id=3", "--set", "servo_bus.overload_after=10.0"});
  DeployedProcess& vehicle = sitl.vehicle;
  DeployedProcess& flight = *sitl.flight;
  EXPECT_EQ(flight.wait(90s), 1) << flight.log() << vehicle.log();
  EXPECT_EQ(vehicle.wait(30s), 0) << vehicle.log();
  const auto f = flight.summary(), v = vehicle.summary();
  EXPECT_EQ(f["success"], false) << f.dump(2);
  EXPECT_NE(
      f["abort_reason"].get<std::string>().find("the arm's servo 3 of 3 (in id order): hardware error 0x20 (overload)"),
      std::string::npos)
      << f.dump(2);
  EXPECT_NE(f["aborted_in"], "wait");
  EXPECT_NE(flight.log().find("handing over to the autopilot's landing (NAV_LAND)"), std::string::npos) << flight.log();
  EXPECT_EQ(v["armed"], false) << v.dump(2);
  EXPECT_EQ(v["landed_state"], "ON_GROUND");
  EXPECT_EQ(v["failsafes"], 0) << "landed on the mission's command, not PX4's failsafe";
}

// The motion capture stops in flight (the NatNet server emulator stops streaming at t = 7 s: on its
// way to the object): the flight's estimate goes stale, and the mission hands the vehicle to the
// autopilot at once, which holds on its own estimate (state_loss_action hold) or lands (the default).
constexpr const char* kMocapStops = "mocap_server.stop_at=7.0";  // the NatNet server stops streaming

TEST(SitlPickAndPlace, WithTheMotionCaptureLostTheAutopilotHoldsOnItsOwnEstimate) {
  if (kSanitizedBuild) GTEST_SKIP() << kRealTimeUnderSanitizers;
  Sitl sitl("sitl_mocap_hold", {"--set", "mission.state_loss_action=hold"}, {"--set", kMocapStops});
  DeployedProcess& vehicle = sitl.vehicle;
  DeployedProcess& flight = *sitl.flight;
  EXPECT_EQ(flight.wait(60s), 1) << flight.log() << vehicle.log();
  std::this_thread::sleep_for(2s);  // the hold, with nobody sending setpoints
  vehicle.child->signal(SIGINT);
  EXPECT_EQ(vehicle.wait(20s), 128 + SIGINT) << vehicle.log();
  const auto f = flight.summary(), v = vehicle.summary();
  EXPECT_NE(f["abort_reason"].get<std::string>().find("no valid state"), std::string::npos) << f.dump(2);
  EXPECT_NE(flight.log().find("handing the vehicle to the autopilot: AUTO.LOITER on its own estimate"),
            std::string::npos)
      << flight.log();
  EXPECT_EQ(v["final_mode"], "AUTO.LOITER") << v.dump(2);
  EXPECT_EQ(v["armed"], true);
  EXPECT_EQ(v["landed_state"], "IN_AIR");
  EXPECT_EQ(v["failsafes"], 0) << "PX4 held on the companion's command, not on its offboard-loss failsafe";
  ASSERT_TRUE(v["final_position"].is_array()) << v.dump(2);
  EXPECT_GT(v["final_position"][2].get<double>(), 0.6) << v.dump(2);
}

TEST(SitlPickAndPlace, WithTheMotionCaptureLostTheAutopilotLands) {
  if (kSanitizedBuild) GTEST_SKIP() << kRealTimeUnderSanitizers;
  Sitl sitl("sitl_mocap_land", {}, {"--set", kMocapStops});
  DeployedProcess& vehicle = sitl.vehicle;
  DeployedProcess& flight = *sitl.flight;
  EXPECT_EQ(flight.wait(60s), 1) << flight.log() << vehicle.log();
  EXPECT_EQ(vehicle.wait(30s), 0) << vehicle.log();
  const auto f = flight.summary(), v = vehicle.summary();
  EXPECT_NE(f["abort_reason"].get<std::string>().find("no valid state"), std::string::npos) << f.dump(2);
  EXPECT_NE(flight.log().find("the autopilot landed and disarmed"), std::string::npos) << flight.log();
  EXPECT_EQ(v["armed"], false) << v.dump(2);
  EXPECT_EQ(v["landed_state"], "ON_GROUND");
  EXPECT_EQ(v["failsafes"], 0);
}

}  // namespace
}  // namespace osprey::test
