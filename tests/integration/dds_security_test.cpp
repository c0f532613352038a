// DDS Security on a deployment (tests/dds/graphs/secure_two_process.yaml, docs/security.md): the
// ground's source reaches the vehicle's sink with the files `scripts/osprey-dev certs` makes;
// intruders (no identity, an identity of another CA, an identity whose permissions lack the topic)
// never get a sample to the vehicle, while the ground's own identity would; `osprey check` names
// each broken file; a tampered governance document stops a process at start.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <thread>

#include "../dds/child_process.hpp"
#include "../dds/dds_test_support.hpp"
#include "../dds/intruder.hpp"
#include "../dds/security_files.hpp"
#include "osprey/dds/error.hpp"
#include "osprey/dds/heartbeat.hpp"
#include "osprey/dds/message_endpoint.hpp"
#include "osprey/dds/security.hpp"
#include "osprey/messages/vector.hpp"
#include "test_support.hpp"

namespace osprey {
namespace {

using namespace std::chrono_literals;

const std::string kGraph = std::string(OSPREY_SOURCE_DIR) + "/tests/dds/graphs/secure_two_process.yaml";

/// A vehicle id, its security files (and another CA's for the same graph) in a temp dir.
struct SecuredDeployment {
  test::TempDir dir;
  std::string vehicle;
  std::vector<std::string> env;
  std::filesystem::path certs, rogue, forged;
  explicit SecuredDeployment(const std::string& name)
      : vehicle(test::unique_vehicle(name)),
        certs(dir.path() / "certs"),
        rogue(dir.path() / "rogue"),
        forged(dir.path() / "forged") {
    env = {"OSPREY_DDS_TEST_VEHICLE=" + vehicle, "OSPREY_DDS_TEST_SECURITY=" + certs.string(),
           "OSPREY_DDS_TEST_DOMAIN=" + std::to_string(test::kDomainSecurity)};
  }
  void make_files() {
    const auto made = test::make_security_files(kGraph, certs, env, "--observer observer");
    ASSERT_EQ(made.exit_code, 0) << made.output;
    std::vector<std::string> rogue_env = env;
    rogue_env[1] = "OSPREY_DDS_TEST_SECURITY=" + rogue.string();
    const auto other = test::make_security_files(kGraph, rogue, rogue_env);
    ASSERT_EQ(other.exit_code, 0) << other.output;
    // The observer (real identity, may write nothing) with permissions of its own making.
    const auto made_forged = test::forge_permissions(certs, rogue, "observer", {topic(), heartbeat("air")}, forged);
    ASSERT_EQ(made_forged.exit_code, 0) << made_forged.output;
  }
  test::CommandResult check() const {
    std::string cmd = "env";
    for (const auto& e : env) cmd += " '" + e + "'";
    return test::run_shell(cmd + " " + OSPREY_CLI + " check " + kGraph);
  }
  std::string topic() const { return "osprey/dds_secure_two_process/" + vehicle + "/source/out"; }
  std::string heartbeat(const std::string& process) const {
    return "osprey/dds_secure_two_process/" + vehicle + "/_link/" + process;
  }
};

struct Process {
  test::TempDir dir;
  std::unique_ptr<test::ChildProcess> child;
  Process(const std::string& process, const std::vector<std::string>& env) {
    child =
        std::make_unique<test::ChildProcess>(std::vector<std::string>{OSPREY_CLI, "run", kGraph, "--process", process,
                                                                      "--summary", (dir.path() / "run.json").string()},
                                             env, (dir.path() / "stderr.txt").string());
  }
  int wait() { return child->wait(30s).value_or(-100); }
  std::string log() const { return test::read_file(dir.path() / "stderr.txt"); }
  nlohmann::json result() const { return nlohmann::json::parse(test::read_file(dir.path() / "run.json")); }
};

/// 50 vectors of 9.0 on `topic` as `identity` (none: an unsecured participant), after waiting up to
/// 2 s for the vehicle's reader.
test::Intrusion intrude(const std::string& topic, const std::optional<dds::SecurityFiles>& identity) {
  dds::QosSpec qos;
  qos.history_depth = 10;
  msg::Vector v;
  v.data = {9.0, 9.0, 9.0};
  return test::intrude(test::kDomainSecurity, topic, identity, v, qos, 2s);
}

/// Polls `log` until it contains `text`.
bool wait_for(const std::function<std::string()>& log, const std::string& text, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (log().find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

TEST(DdsSecurity, SecuredProcessesExchangeMessagesAndIntrudersReachNothing) {
  SecuredDeployment d("secure");
  ASSERT_NO_FATAL_FAILURE(d.make_files());
  const auto checked = d.check();
  ASSERT_EQ(checked.exit_code, 0) << checked.output;
  EXPECT_NE(checked.output.find("security: encrypt"), std::string::npos) << checked.output;
  Process air("air", d.env);
  Process ground("ground", d.env);
  ASSERT_TRUE(wait_for([&] { return air.log(); }, "-> sink.in", 20s)) << air.log();
  // No identity, and an identity of another CA: never authenticated, so never matched.
  EXPECT_EQ(intrude(d.topic(), std::nullopt).matched, 0u);
  EXPECT_EQ(intrude(d.topic(), dds::identity_files(d.rogue, "ground")).matched, 0u);
  // A valid identity whose permissions do not grant the topic: its own participant refuses the
  // writer.
  const test::Intrusion observer = intrude(d.topic(), dds::identity_files(d.certs, "observer"));
  EXPECT_FALSE(observer.writer_created);
  EXPECT_NE(observer.refusal.find("dds_create_writer"), std::string::npos) << observer.refusal;
  // The same identity lying about its permissions (it grants itself the topic, signed by another
  // permissions CA): its participant writes, the vehicle never matches it.
  const test::Intrusion forged = intrude(d.topic(), dds::identity_files(d.forged, "observer"));
  EXPECT_TRUE(forged.writer_created) << forged.refusal;
  EXPECT_EQ(forged.matched, 0u);
  ASSERT_EQ(air.wait(), 0) << air.log();
  ASSERT_EQ(ground.wait(), 0) << ground.log();
  const auto a = air.result(), g = ground.result();
  const auto received = a["reports"]["dds"][d.topic()]["received"].get<int>();
  EXPECT_GE(received, 20) << a.dump(2);
  // Every sample the vehicle took came from the ground, and the last was the ground's 1.0: it never
  // acted on an intruder's 9.0.
  EXPECT_LE(received, g["reports"]["dds"][d.topic()]["written"].get<int>()) << a.dump(2) << g.dump(2);
  EXPECT_EQ(a["reports"]["sink"]["last"], nlohmann::json::parse("[1.0, 1.0, 1.0]"));
  EXPECT_NE(air.log().find("DDS Security (encrypt): identity 'air'"), std::string::npos) << air.log();
  // The vehicle logs each refusal: the unauthenticated participant (osprey, from Cyclone's
  // discovery trace), the other CA's identity and the forged permissions (Cyclone, and osprey).
  EXPECT_NE(air.log().find("it is not authenticated (no identity"), std::string::npos) << air.log();
  EXPECT_NE(air.log().find("handshake reply failed: Certificate not valid"), std::string::npos) << air.log();
  EXPECT_NE(air.log().find("refused a participant's identity (handshake failed, it is never matched)"),
            std::string::npos)
      << air.log();
  EXPECT_NE(air.log().find("its permissions document does not verify with this process's permissions CA"),
            std::string::npos)
      << air.log();
}

// Heartbeats are per process (osprey/<graph>/<vehicle>/_link/<process>): the permissions let each
// process write its own topic only, and a heartbeat on a process's topic under another name counts
// for no one.
TEST(DdsSecurity, AProcessCannotSendAnothersHeartbeat) {
  SecuredDeployment d("heartbeat");
  ASSERT_NO_FATAL_FAILURE(d.make_files());
  // Each process publishes its own heartbeat topic only (osprey deploy-topics, which the
  // permissions come from).
  std::string cmd = "env";
  for (const auto& e : d.env) cmd += " '" + e + "'";
  const auto listing = test::run_shell(cmd + " " + OSPREY_CLI + " deploy-topics " + kGraph);
  ASSERT_EQ(listing.exit_code, 0) << listing.output;
  const auto air_at = listing.output.find("process air\n"), ground_at = listing.output.find("process ground\n");
  ASSERT_NE(air_at, std::string::npos) << listing.output;
  ASSERT_NE(ground_at, std::string::npos) << listing.output;
  const auto section = [&](std::size_t at) {
    const auto next = listing.output.find("process ", at + 1);
    return listing.output.substr(at, next == std::string::npos ? std::string::npos : next - at);
  };
  EXPECT_NE(section(air_at).find("publish " + d.heartbeat("air") + "\n"), std::string::npos) << listing.output;
  EXPECT_EQ(section(air_at).find("publish " + d.heartbeat("ground")), std::string::npos) << listing.output;
  EXPECT_NE(section(ground_at).find("publish " + d.heartbeat("ground") + "\n"), std::string::npos) << listing.output;
  EXPECT_EQ(section(ground_at).find("publish " + d.heartbeat("air")), std::string::npos) << listing.output;
  Process air("air", d.env);
  Process ground("ground", d.env);
  ASSERT_TRUE(wait_for([&] { return ground.log(); }, "-> DDS topic", 20s)) << ground.log();
  dds::QosSpec qos;
  qos.reliability = dds::QosSpec::Reliability::kBestEffort;
  qos.history_depth = 1;
  dds::Heartbeat h;
  h.process = "air";
  // The ground's own identity may not write the air's heartbeat topic: refused by its participant.
  const test::Intrusion own =
      test::intrude(test::kDomainSecurity, d.heartbeat("air"), dds::identity_files(d.certs, "ground"), h, qos, 2s);
  EXPECT_FALSE(own.writer_created);
  EXPECT_NE(own.refusal.find("dds_create_writer"), std::string::npos) << own.refusal;
  // An identity whose permissions (signed by another permissions CA) grant it the air's topic:
  // the ground never matches it.
  const test::Intrusion forged =
      test::intrude(test::kDomainSecurity, d.heartbeat("air"), dds::identity_files(d.forged, "observer"), h, qos, 2s);
  EXPECT_TRUE(forged.writer_created) << forged.refusal;
  EXPECT_EQ(forged.matched, 0u);
  // The ground's identity on its own topic, claiming to be the air: DDS lets it write, the air's
  // link monitor drops it and says so.
  const test::Intrusion claim =
      test::intrude(test::kDomainSecurity, d.heartbeat("ground"), dds::identity_files(d.certs, "ground"), h, qos, 5s);
  EXPECT_TRUE(claim.writer_created) << claim.refusal;
  EXPECT_EQ(claim.matched, 1u);
  ASSERT_EQ(air.wait(), 0) << air.log();
  ASSERT_EQ(ground.wait(), 0) << ground.log();
  const auto a = air.result(), g = ground.result();
  EXPECT_NE(air.log().find("dropped a heartbeat claiming process 'air' on the heartbeat topic of process 'ground'"),
            std::string::npos)
      << air.log();
  EXPECT_GT(a["reports"]["dds"]["link"]["ground"]["impostor_heartbeats"].get<int>(), 0) << a.dump(2);
  EXPECT_GT(g["reports"]["dds"]["link"]["air"]["heartbeats"].get<int>(), 0) << g.dump(2);
  EXPECT_FALSE(g["reports"]["dds"]["link"]["air"].contains("impostor_heartbeats")) << g.dump(2);
  EXPECT_NE(ground.log().find("its permissions document does not verify"), std::string::npos) << ground.log();
}

// The control for the test above: the same intrusion under the ground's own identity reaches the
// vehicle (so the intruders above were refused by security, not missed by timing).
TEST(DdsSecurity, TheGroundsOwnIdentityDoesReachTheVehicle) {
  SecuredDeployment d("control");
  ASSERT_NO_FATAL_FAILURE(d.make_files());
  Process air("air", d.env);
  Process ground("ground", d.env);
  EXPECT_EQ(intrude(d.topic(), dds::identity_files(d.certs, "ground")).matched, 1u);
  ASSERT_EQ(air.wait(), 0) << air.log();
  ASSERT_EQ(ground.wait(), 0) << ground.log();
  const auto a = air.result(), g = ground.result();
  EXPECT_GT(a["reports"]["dds"][d.topic()]["received"].get<int>(), g["reports"]["dds"][d.topic()]["written"].get<int>())
      << a.dump(2) << g.dump(2);
}

TEST(DdsSecurity, ATamperedGovernanceIsRefusedAtStart) {
  SecuredDeployment d("tampered");
  ASSERT_NO_FATAL_FAILURE(d.make_files());
  std::string text = test::read_file(d.certs / "governance.p7s");
  const auto at = text.find("<rtps_protection_kind>SIGN");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, std::string("<rtps_protection_kind>SIGN").size(), "<rtps_protection_kind>NONE");
  std::ofstream(d.certs / "governance.p7s") << text;
  const auto checked = d.check();
  EXPECT_EQ(checked.exit_code, 2) << checked.output;
  EXPECT_NE(checked.output.find((d.certs / "governance.p7s").string() + ": its signature does not verify"),
            std::string::npos)
      << checked.output;
  Process air("air", d.env);
  EXPECT_NE(air.wait(), 0) << air.log();
  EXPECT_NE(air.log().find("DDS Security refused to create the participant of identity 'air'"), std::string::npos)
      << air.log();
}

/// `osprey check` on a copy of good files with one thing broken: exit 2 and `expected` in its output.
void expect_check_refuses(SecuredDeployment& d, const std::function<void(const std::filesystem::path&)>& damage,
                          const std::string& expected) {
  const auto good = d.dir.path() / "good";
  if (!std::filesystem::exists(good)) std::filesystem::copy(d.certs, good, std::filesystem::copy_options::recursive);
  std::filesystem::remove_all(d.certs);
  std::filesystem::copy(good, d.certs, std::filesystem::copy_options::recursive);
  damage(d.certs);
  const auto checked = d.check();
  EXPECT_EQ(checked.exit_code, 2) << checked.output;
  EXPECT_NE(checked.output.find(expected), std::string::npos) << "expected: " << expected << "\n" << checked.output;
}

/// Rewrites the ground's permissions (its unsigned XML in ca/) with `edit` and signs them again.
void resign_ground(const std::filesystem::path& certs, const std::function<void(std::string&)>& edit) {
  std::string xml = test::read_file(certs / "ca" / "ground.permissions.xml");
  edit(xml);
  std::ofstream(certs / "ca" / "ground.permissions.xml") << xml;
  const auto signed_ =
      test::sign_with_permissions_ca(certs, certs / "ca" / "ground.permissions.xml", certs / "ground.permissions.p7s");
  ASSERT_EQ(signed_.exit_code, 0) << signed_.output;
}

TEST(DdsSecurity, CheckNamesEachBrokenFile) {
  SecuredDeployment d("check");
  ASSERT_NO_FATAL_FAILURE(d.make_files());
  const auto c = d.certs.string();
  expect_check_refuses(
      d, [](const auto& dir) { std::filesystem::remove(dir / "air.key.pem"); },
      "process 'air': " + c + "/air.key.pem: missing");
  expect_check_refuses(
      d,
      [](const auto& dir) {
        std::filesystem::copy_file(dir / "ca" / "ground.permissions.xml", dir / "ground.permissions.p7s",
                                   std::filesystem::copy_options::overwrite_existing);
      },
      c + "/ground.permissions.p7s: not an S/MIME signed document (unsigned?");
  expect_check_refuses(
      d,
      [&](const auto& dir) {
        std::filesystem::copy_file(d.rogue / "air.cert.pem", dir / "air.cert.pem",
                                   std::filesystem::copy_options::overwrite_existing);
      },
      c + "/air.cert.pem: not issued by the identity CA");
  expect_check_refuses(
      d,
      [](const auto& dir) {
        resign_ground(dir, [](std::string& xml) {
          const auto at = xml.find("<not_after>");
          xml.replace(at, std::string("<not_after>2026-01-01T00:00:00").size(), "<not_after>2001-01-01T00:00:00");
        });
      },
      "grant 'ground' expired at 2001-01-01T00:00:00");
  expect_check_refuses(
      d,
      [&](const auto& dir) {
        resign_ground(dir, [&](std::string& xml) {
          const auto at = xml.find("<topic>" + d.topic() + "</topic>");
          xml.erase(at, ("<topic>" + d.topic() + "</topic>").size());
        });
      },
      "grant 'ground' does not allow publishing '" + d.topic() + "', which it writes");
  // Heartbeats are per process: a grant that lets the ground send the air's is refused.
  expect_check_refuses(
      d,
      [&](const auto& dir) {
        resign_ground(dir, [&](std::string& xml) {
          xml.insert(xml.find("<topics>") + std::string("<topics>").size(),
                     "<topic>" + d.heartbeat("air") + "</topic>");
        });
      },
      "allows publishing '" + d.heartbeat("air") + "', which only another process of the deployment writes");
}

}  // namespace
}  // namespace osprey
