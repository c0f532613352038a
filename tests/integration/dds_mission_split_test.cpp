// The NMPC pick-and-place split over two processes on loopback (configs/graphs/
// sim_pick_and_place_split.yaml): ground (planner, mission) and air (plant, estimator,
// controllers, failsafe) in real time. The mission succeeds as in one process; killing the ground
// mid-mission makes the vehicle hold on board within the failsafe timeout, and a restarted ground
// resumes and completes the mission on `osprey mission resume`. About 15 s and 30 s real time.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <iostream>

#include "../dds/dds_test_support.hpp"
#include "../dds/deployed_mission.hpp"
#include "../dds/intruder.hpp"
#include "../dds/security_files.hpp"
#include "osprey/messages/mission.hpp"

namespace osprey::test {
namespace {

using namespace std::chrono_literals;

constexpr double kTimeout = 0.5;           // deploy.failsafe.timeout_s of the split graph
constexpr double kFailsafePeriod = 0.004;  // failsafe at 250 Hz
// How late a real-time step may be released on a loaded 2-core machine (seen: 24 us past a period
// while four builds ran); the hold's timing bound allows it.
constexpr double kReleaseJitter = 0.02;

TEST(DdsMissionSplit, GroundAndAirProcessesPickAndPlaceLikeOneProcess) {
  if (kSanitizedBuild) GTEST_SKIP() << kRealTimeUnderSanitizers;
  const auto env = deploy_env(kDomainMissionSplit, unique_vehicle("split"));
  DeployedProcess air("air", env);
  DeployedProcess ground("ground", env);
  ASSERT_EQ(ground.wait(60s), 0) << ground.log();
  ASSERT_EQ(air.wait(20s), 0) << air.log();
  const auto g = ground.summary(), a = air.summary();
  EXPECT_EQ(g["success"], true) << g.dump(2);
  EXPECT_EQ(g["grasped"], true);
  EXPECT_EQ(g["placed"], true);
  EXPECT_LT(g["placement_error_m"].get<double>(), 0.05);
  EXPECT_EQ(g["stop_reason"], "mission: mission complete");
  EXPECT_EQ(g["link"]["air"]["state"], "up") << g.dump(2);
  EXPECT_EQ(g["link"]["air"]["losses"], 0);
  // The vehicle's process ended on the mission's word, never held, and the object lies on the pad.
  EXPECT_EQ(a["stop_reason"], "failsafe: the mission ended (command 2 from the ground)") << a.dump(2);
  EXPECT_EQ(a["failsafe_holds"], 0);
  EXPECT_EQ(a["object_held"], false);
  EXPECT_LT(a["object_distance_to_place"].get<double>(), 0.05);
  EXPECT_EQ(a["link"]["ground"]["losses"], 0);
  EXPECT_NE(ground.log().find("adopted the clock of process 'air'"), std::string::npos) << ground.log();
}

// The same mission under DDS Security (tests/dds/graphs/secure_split.yaml, docs/security.md):
// identities, governance and permissions from `scripts/osprey-dev certs` (valid one day). While it
// flies, four intruders send the vehicle "mission finished" (MissionCommand 2, which ends the
// vehicle's run) on the mission's command topic to it: no identity, an identity of another CA, a
// valid identity whose permissions lack the topic, and that identity with permissions of its own
// making (signed by another permissions CA). The vehicle acts on none of them (it flies the
// mission to the end, and ends on the ground's command) and logs each refusal it sees.
TEST(DdsMissionSplit, SecuredGroundAndAirPickAndPlaceWhileIntrudersCommandTheVehicle) {
  if (kSanitizedBuild) GTEST_SKIP() << kRealTimeUnderSanitizers;
  const std::string graph = std::string(OSPREY_SOURCE_DIR) + "/tests/dds/graphs/secure_split.yaml";
  TempDir dir;
  const auto certs = dir.path() / "certs", rogue = dir.path() / "rogue", forged = dir.path() / "forged";
  const std::string vehicle = unique_vehicle("secure");
  auto env = deploy_env(kDomainMissionSecure, vehicle);
  env.push_back("OSPREY_SECURITY_DIR=" + certs.string());
  const CommandResult made = make_security_files(graph, certs, env, "--observer observer");
  ASSERT_EQ(made.exit_code, 0) << made.output;
  auto rogue_env = env;
  rogue_env.back() = "OSPREY_SECURITY_DIR=" + rogue.string();
  const CommandResult other = make_security_files(graph, rogue, rogue_env);
  ASSERT_EQ(other.exit_code, 0) << other.output;
  const std::string command_topic = "osprey/sim_pick_and_place_split_secure/" + vehicle + "/mission/vehicle_command";
  const CommandResult forging = forge_permissions(certs, rogue, "observer", {command_topic}, forged);
  ASSERT_EQ(forging.exit_code, 0) << forging.output;

  DeployedProcess air("air", env, {}, {}, graph);
  DeployedProcess ground("ground", env, {}, {}, graph);
  ASSERT_TRUE(ground.wait_for_log("adopted the clock of process 'air'", 60s)) << ground.log() << air.log();
  msg::MissionCommand finished;
  finished.command = msg::MissionCommand::kFinished;
  dds::QosSpec qos;
  qos.history_depth = 8;
  const auto attack = [&](const std::optional<dds::SecurityFiles>& identity) {
    return intrude(kDomainMissionSecure, command_topic, identity, finished, qos, 2s, 20);
  };
  const Intrusion plain = attack(std::nullopt);
  const Intrusion other_ca = attack(dds::identity_files(rogue, "ground"));
  const Intrusion observer = attack(dds::identity_files(certs, "observer"));
  const Intrusion lying = attack(dds::identity_files(forged, "observer"));
  EXPECT_EQ(plain.matched, 0u);
  EXPECT_EQ(other_ca.matched, 0u);
  EXPECT_FALSE(observer.writer_created);
  EXPECT_NE(observer.refusal.find("dds_create_writer"), std::string::npos) << observer.refusal;
  EXPECT_TRUE(lying.writer_created) << lying.refusal;
  EXPECT_EQ(lying.matched, 0u);

  ASSERT_EQ(ground.wait(60s), 0) << ground.log();
  ASSERT_EQ(air.wait(20s), 0) << air.log();
  const auto g = ground.summary(), a = air.summary();
  EXPECT_EQ(g["success"], true) << g.dump(2);
  EXPECT_EQ(g["placed"], true);
  EXPECT_LT(g["placement_error_m"].get<double>(), 0.05);
  EXPECT_EQ(g["stop_reason"], "mission: mission complete");
  EXPECT_EQ(g["link"]["air"]["losses"], 0) << g.dump(2);
  // The vehicle ended on the ground's command after the object lay on the pad, never before.
  EXPECT_EQ(a["stop_reason"], "failsafe: the mission ended (command 2 from the ground)") << a.dump(2);
  EXPECT_EQ(a["failsafe_holds"], 0);
  EXPECT_EQ(a["object_held"], false);
  EXPECT_LT(a["object_distance_to_place"].get<double>(), 0.05);
  EXPECT_NE(air.log().find("DDS Security (encrypt): identity 'air'"), std::string::npos) << air.log();
  EXPECT_NE(ground.log().find("DDS Security (encrypt): identity 'ground'"), std::string::npos) << ground.log();
  // The vehicle's log names the refusals it saw: the unauthenticated participant, the other CA's
  // identity (when the vehicle validates its certificate first) and the forged permissions.
  EXPECT_NE(air.log().find("it is not authenticated (no identity"), std::string::npos) << air.log();
  EXPECT_NE(air.log().find("its permissions document does not verify"), std::string::npos) << air.log();
  // The resume command of a secured deployment needs the ground's identity.
  CommandResult refused = run_shell("env OSPREY_SECURITY_DIR=" + certs.string() + " " + OSPREY_CLI +
                                    " mission resume " + graph + " --wait 1");
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("give --identity DIR/NAME"), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find(certs.string() + "/ground"), std::string::npos) << refused.output;
}

TEST(DdsMissionSplit, KilledGroundHoldsOnBoardAndARestartedGroundResumes) {
  if (kSanitizedBuild) GTEST_SKIP() << kRealTimeUnderSanitizers;
  const auto env = deploy_env(kDomainMissionFailsafe, unique_vehicle("failsafe"));
  DeployedProcess air("air", env);
  auto ground = std::make_unique<DeployedProcess>("ground", env);
  // Kill the ground while the vehicle carries the object to the drop-off.
  ASSERT_TRUE(ground->wait_for_log("phase retrieve -> place", 40s)) << ground->log() << air.log();
  std::this_thread::sleep_for(1s);
  ground->child->kill_hard();
  ASSERT_TRUE(air.wait_for_log("link lost", 5s)) << air.log();
  ASSERT_TRUE(air.wait_for_log("link to process 'ground' LOST", 5s)) << air.log();
  std::this_thread::sleep_for(1500ms);  // holding

  auto ground2 = std::make_unique<DeployedProcess>("ground", env);
  ASSERT_TRUE(ground2->wait_for_log("waiting for a resume command", 20s)) << ground2->log();
  EXPECT_TRUE(ground2->wait_for_log("process 'air' reports hold (its on-board failsafe holds)", 5s)) << ground2->log();
  // The link is back, but the vehicle stays in hold without the command.
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(air.log().find("resume commanded"), std::string::npos) << air.log();
  const CommandResult resume =
      run_cli("mission resume " + kSplitGraph + " --domain " + std::to_string(kDomainMissionFailsafe) + " --vehicle " +
              unique_vehicle("failsafe"));
  ASSERT_EQ(resume.exit_code, 0) << resume.output;
  ASSERT_EQ(ground2->wait(60s), 0) << ground2->log();
  ASSERT_EQ(air.wait(20s), 0) << air.log();

  const auto g = ground2->summary(), a = air.summary();
  EXPECT_EQ(g["success"], true) << g.dump(2) << ground2->log();
  EXPECT_EQ(g["placed"], true);
  EXPECT_EQ(g["mission_resumes"], 1);
  EXPECT_NE(ground2->log().find("the gripper holds the object: place"), std::string::npos) << ground2->log();
  EXPECT_EQ(a["failsafe_holds"], 1) << a.dump(2);
  EXPECT_EQ(a["failsafe_resumes"], 1);
  EXPECT_EQ(a["object_held"], false);
  EXPECT_LT(a["object_distance_to_place"].get<double>(), 0.05);
  EXPECT_EQ(a["link"]["ground"]["losses"], 1) << a.dump(2);
  EXPECT_EQ(a["link"]["ground"]["state"], "up");

  // From the air's recorded failsafe status [status, heartbeat age, reference age]: the hold
  // began within timeout + one failsafe period (+ release jitter) of the last heartbeat, and the vehicle stayed near
  // where it was while it held.
  const auto status = air.csv("failsafe.status");
  ASSERT_FALSE(status.empty());
  std::size_t first_hold = 0;
  for (std::size_t i = 1; i < status.size() && !first_hold; ++i)
    if (status[i][1] == 2.0 && status[i - 1][1] == 1.0) first_hold = i;
  ASSERT_GT(first_hold, 0u);
  const double heartbeat_age = status[first_hold][2];
  EXPECT_GT(heartbeat_age, kTimeout);
  EXPECT_LE(heartbeat_age, kTimeout + kFailsafePeriod + kReleaseJitter)
      << "hold began " << heartbeat_age << " s after the last heartbeat";
  RecordProperty("hold_after_last_heartbeat_s", std::to_string(heartbeat_age));
  std::cout << "hold began " << heartbeat_age << " s after the last heartbeat\n";
  // The hold reference was published at that step.
  const auto refs = air.csv("failsafe.reference");
  bool hold_reference = false;
  for (const auto& r : refs)
    if (r[0] == status[first_hold][0]) hold_reference = true;
  EXPECT_TRUE(hold_reference);
}

}  // namespace
}  // namespace osprey::test
