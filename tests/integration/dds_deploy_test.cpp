// A graph deployed over two processes on the loopback config (tests/dds/graphs/two_process.yaml):
// `osprey run --process air` and `--process ground` exchange messages over DDS, two vehicles
// share one domain without crosstalk, a QoS mismatch fails the run loudly, and `osprey check`
// validates the split.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "../dds/child_process.hpp"
#include "../dds/dds_test_support.hpp"
#include "osprey/core/graph.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/dds/message_endpoint.hpp"
#include "osprey/messages/mission.hpp"
#include "osprey/messages/vector.hpp"
#include "test_support.hpp"

namespace osprey {
namespace {

using namespace std::chrono_literals;

const std::string kGraph = std::string(OSPREY_SOURCE_DIR) + "/tests/dds/graphs/two_process.yaml";

struct Process {
  test::TempDir dir;
  std::unique_ptr<test::ChildProcess> child;
  Process(const std::string& process, const std::string& vehicle_id, const std::string& reliability,
          const std::vector<std::string>& extra = {}) {
    std::vector<std::string> argv = {
        OSPREY_CLI, "run", kGraph, "--process", process, "--summary", (dir.path() / "run.json").string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    child = std::make_unique<test::ChildProcess>(
        argv,
        std::vector<std::string>{"OSPREY_DDS_TEST_VEHICLE=" + vehicle_id, "OSPREY_DDS_TEST_RELIABILITY=" + reliability},
        (dir.path() / "stderr.txt").string());
  }
  int wait() { return child->wait(30s).value_or(-100); }
  std::string log() const { return test::read_file(dir.path() / "stderr.txt"); }
  nlohmann::json result() const { return nlohmann::json::parse(test::read_file(dir.path() / "run.json")); }
};

TEST(DdsDeploy, TwoProcessesExchangeMessagesOverDds) {
  const std::string v = test::unique_vehicle("pair");
  Process air("air", v, "reliable");
  Process ground("ground", v, "reliable");
  ASSERT_EQ(air.wait(), 0) << air.log();
  ASSERT_EQ(ground.wait(), 0) << ground.log();
  const std::string topic = "osprey/dds_two_process/" + v + "/source/out";
  const auto a = air.result(), g = ground.result();
  EXPECT_GE(a["reports"]["sink"]["received"].get<int>(), 20) << a.dump(2);
  EXPECT_EQ(a["reports"]["sink"]["last"], nlohmann::json::parse("[1.0, 1.0, 1.0]"));
  EXPECT_GE(a["reports"]["dds"][topic]["received"].get<int>(), 20) << a.dump(2);
  EXPECT_EQ(a["reports"]["dds"][topic]["rejected"].get<int>(), 0);
  EXPECT_GE(g["reports"]["dds"][topic]["written"].get<int>(), 90) << g.dump(2);
  EXPECT_EQ(g["reports"]["dds"][topic]["write_failures"].get<int>(), 0);
  // Each process ran only its own nodes.
  ASSERT_EQ(a["nodes"].size(), 1u);
  EXPECT_EQ(a["nodes"][0]["name"], "sink");
  ASSERT_EQ(g["nodes"].size(), 1u);
  EXPECT_EQ(g["nodes"][0]["name"], "source");
}

// The clock owner started first waits for the other process's heartbeats before its clock
// starts: the air, started 1.5 s later, still gets (nearly) all of the ground's 100 messages,
// where it used to adopt a clock already at t = 1.5 s and miss most of them (it got 9).
TEST(DdsDeploy, TheClockOwnerStartedFirstWaitsForItsPeers) {
  const std::string v = test::unique_vehicle("clock");
  const std::string graph = std::string(OSPREY_SOURCE_DIR) + "/tests/dds/graphs/clock_owner.yaml";
  const std::vector<std::string> env = {"OSPREY_DDS_TEST_VEHICLE=" + v};
  test::TempDir dir;
  const auto start = [&](const std::string& process) {
    return std::make_unique<test::ChildProcess>(
        std::vector<std::string>{OSPREY_CLI, "run", graph, "--process", process, "--summary",
                                 (dir.path() / (process + ".json")).string()},
        env, (dir.path() / (process + ".txt")).string());
  };
  const auto log = [&](const std::string& process) { return test::read_file(dir.path() / (process + ".txt")); };
  auto ground = start("ground");
  const std::string waiting = "waiting for the heartbeats of 'air' before the clock starts (deploy 'clock': ground)";
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (log("ground").find("heartbeats on DDS topic") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(20ms);
  std::this_thread::sleep_for(1500ms);
  EXPECT_NE(log("ground").find(waiting), std::string::npos) << log("ground");
  EXPECT_EQ(log("ground").find("every process is up"), std::string::npos)
      << "the ground's clock started before the air was up:\n"
      << log("ground");
  auto air = start("air");
  ASSERT_EQ(ground->wait(30s).value_or(-100), 0) << log("ground");
  ASSERT_EQ(air->wait(30s).value_or(-100), 0) << log("air");
  EXPECT_NE(log("ground").find("every process is up: the clock starts"), std::string::npos) << log("ground");
  EXPECT_NE(log("air").find("adopted the clock of process 'ground'"), std::string::npos) << log("air");
  const auto a = nlohmann::json::parse(test::read_file(dir.path() / "air.json"));
  const auto g = nlohmann::json::parse(test::read_file(dir.path() / "ground.json"));
  // 100 releases; a loaded machine may skip a few (overruns).
  const int published = g["reports"]["source"]["published"].get<int>();
  EXPECT_GE(published, 90) << g.dump(2);
  EXPECT_GE(a["reports"]["sink"]["received"].get<int>(), published - 5) << a.dump(2) << log("air");
}

TEST(DdsDeploy, TwoVehiclesShareTheDomainWithoutCrosstalk) {
  const std::string v1 = test::unique_vehicle("one"), v2 = test::unique_vehicle("two");
  Process air1("air", v1, "reliable", {"--set", "sink.expect_max_messages=105"});
  Process air2("air", v2, "reliable",
               {"--set", "sink.expect_last=[2.0, 2.0, 2.0]", "--set", "sink.expect_max_messages=105"});
  Process ground1("ground", v1, "reliable");
  Process ground2("ground", v2, "reliable", {"--set", "source.offset=2.0"});
  ASSERT_EQ(air1.wait(), 0) << air1.log();
  ASSERT_EQ(air2.wait(), 0) << air2.log();
  ASSERT_EQ(ground1.wait(), 0) << ground1.log();
  ASSERT_EQ(ground2.wait(), 0) << ground2.log();
  EXPECT_EQ(air1.result()["reports"]["sink"]["last"], nlohmann::json::parse("[1.0, 1.0, 1.0]"));
  EXPECT_EQ(air2.result()["reports"]["sink"]["last"], nlohmann::json::parse("[2.0, 2.0, 2.0]"));
  // Heartbeats stay per vehicle too: both grounds are called 'ground', so crosstalk would double
  // the count (10 Hz over a 2 s run: about 20 from one ground).
  for (Process* air : {&air1, &air2}) {
    const auto link = air->result()["reports"]["dds"]["link"];
    ASSERT_EQ(link.size(), 1u) << link.dump(2);
    EXPECT_GE(link["ground"]["heartbeats"].get<int>(), 10) << link.dump(2);
    EXPECT_LE(link["ground"]["heartbeats"].get<int>(), 26) << link.dump(2);
  }
}

TEST(DdsDeploy, AMissionCommandReachesOnlyItsVehicle) {
  // `osprey mission resume --vehicle V` writes on V's command topic; a reader of another vehicle's
  // command topic on the same domain sees nothing. Reliable readers with the deployed process's
  // QoS (the command waits for their acknowledgement).
  const std::string graph = std::string(OSPREY_SOURCE_DIR) + "/configs/graphs/sim_pick_and_place_split.yaml";
  const std::string v1 = test::unique_vehicle("cmd_one"), v2 = test::unique_vehicle("cmd_two");
  const std::string domain = std::to_string(test::kDomainDeploy);
  const auto topic = [](const std::string& v) { return "osprey/sim_pick_and_place_split/" + v + "/_mission/command"; };
  const dds::Participant participant(test::kDomainDeploy);
  dds::QosSpec qos;
  qos.history_depth = 8;
  dds::MessageReader reader1(participant, topic(v1), msg::MissionCommand::kTypeName, qos);
  dds::MessageReader reader2(participant, topic(v2), msg::MissionCommand::kTypeName, qos);
  const auto resume = test::run_cli("mission resume " + graph + " --domain " + domain + " --vehicle " + v1);
  ASSERT_EQ(resume.exit_code, 0) << resume.output;
  EXPECT_NE(resume.output.find("resume sent to " + topic(v1) + " (mission.command)"), std::string::npos)
      << resume.output;
  std::vector<int> got1, got2;
  const auto sink = [](std::vector<int>& into) {
    return [&into](std::shared_ptr<const void> m) {
      into.push_back(static_cast<const msg::MissionCommand*>(m.get())->command);
    };
  };
  reader1.wait(5s);
  reader1.take(sink(got1));
  std::this_thread::sleep_for(500ms);
  reader2.take(sink(got2));
  EXPECT_EQ(got1, std::vector<int>{msg::MissionCommand::kResume});
  EXPECT_TRUE(got2.empty());
  // Nobody reads a third vehicle's commands: the command fails loudly instead of vanishing.
  const auto nobody = test::run_cli("mission resume " + graph + " --domain " + domain + " --vehicle " +
                                    test::unique_vehicle("none") + " --wait 1");
  EXPECT_EQ(nobody.exit_code, 1);
  EXPECT_NE(nobody.output.find("no process reads"), std::string::npos) << nobody.output;
}

TEST(DdsDeploy, QosMismatchFailsTheRunLoudly) {
  const std::string v = test::unique_vehicle("mismatch");
  // The mismatch stops both runs as soon as discovery reports it; the long duration only gives a
  // slow (loaded or sanitized) machine time to get there (at 2 s, one ASan run ended first).
  // Both sides fail because the first to notice keeps its endpoints for BridgeSet's linger.
  Process air("air", v, "reliable", {"--duration", "8"});
  Process ground("ground", v, "best_effort", {"--duration", "8"});  // a ground from another version of the graph
  EXPECT_EQ(air.wait(), 1) << air.log();
  EXPECT_EQ(ground.wait(), 1) << ground.log();
  const std::string topic = "osprey/dds_two_process/" + v + "/source/out";
  EXPECT_NE(air.log().find("[error] [dds] QoS mismatch on topic '" + topic +
                           "': a writer does not offer what this reader requests (reliability;"),
            std::string::npos)
      << air.log();
  EXPECT_NE(air.log().find("run FAILED: dds: QoS mismatch"), std::string::npos) << air.log();
  EXPECT_NE(ground.log().find("a reader requests what this writer does not offer (reliability;"), std::string::npos)
      << ground.log();
}

TEST(DdsDeploy, CheckShowsTheSplitAndItsTopics) {
  const auto r = test::run_cli("check " + kGraph);
  // ${OSPREY_DDS_TEST_*} are not set here: check must name the missing variable.
  EXPECT_EQ(r.exit_code, 2) << r.output;
  setenv("OSPREY_DDS_TEST_VEHICLE", "uav7", 1);
  setenv("OSPREY_DDS_TEST_RELIABILITY", "best_effort", 1);
  const auto ok = test::run_cli("check " + kGraph);
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("deployment: domain 122, vehicle 'uav7'\n  process 'ground': source\n  process 'air': sink\n"
                           "  1 connection(s) between processes over DDS\n    source.out (ground) -> sink.in (air): "
                           "osprey/dds_two_process/uav7/source/out [osprey.msg.Vector; best_effort, keep_last 10"),
            std::string::npos)
      << ok.output;
  const auto bad = test::run_cli("run " + kGraph + " --process airr");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("the deployment has no process 'airr' (did you mean 'air'?)"), std::string::npos)
      << bad.output;
}

std::string check_error(const std::string& deploy) {
  test::TempDir dir;
  const auto graph = dir.write("g.yaml", R"(osprey: 1
nodes:
  - {name: source, plugin: mock_source, rate: 10}
  - {name: sink, plugin: mock_sink, rate: 10}
connections:
  - {from: source.out, to: sink.in, qos: {reliability: reliable}}
)" + deploy);
  const auto r = test::run_cli("check " + graph.string());
  return std::to_string(r.exit_code) + ": " + r.output;
}

// A link input hears only the processes its node exchanges messages with: in three processes, the
// sink (air) hears the ground that feeds it, not the logbook.
TEST(DdsDeploy, BridgePeersAreTheOtherEndsOfANodesConnections) {
  test::TempDir dir;
  const auto file = dir.write("g.yaml", R"(osprey: 1
nodes:
  - {name: source, plugin: mock_source, rate: 10}
  - {name: sink, plugin: mock_sink, rate: 10}
  - {name: log, plugin: mock_sink, rate: 10}
  - {name: alone, plugin: mock_source, rate: 10}
connections:
  - {from: source.out, to: sink.in}
  - {from: source.out, to: log.in}
deploy: {processes: {air: [sink], ground: [source, alone], logbook: [log]}}
)");
  PluginLoader loader({::osprey::test::built_plugins()});
  const ValidatedGraph g = validate_graph(parse_graph(file), loader);
  EXPECT_EQ(bridge_peers(g, "sink"), std::vector<std::string>{"ground"});
  EXPECT_EQ(bridge_peers(g, "log"), std::vector<std::string>{"ground"});
  EXPECT_EQ(bridge_peers(g, "source"), (std::vector<std::string>{"air", "logbook"}));
  EXPECT_TRUE(bridge_peers(g, "alone").empty());
}

TEST(DdsDeploy, CheckRejectsABadSplit) {
  EXPECT_NE(check_error("deploy: {processes: {air: [sink], ground: [sorce]}}\n")
                .find("process 'ground' names unknown node 'sorce' (did you mean 'source'?)"),
            std::string::npos);
  EXPECT_NE(check_error("deploy: {processes: {air: [sink]}}\n").find("deploy assigns no process to node(s) 'source'"),
            std::string::npos);
  EXPECT_NE(check_error("deploy: {processes: {air: [sink, source], ground: [source]}}\n")
                .find("node 'source' is in two processes"),
            std::string::npos);
  EXPECT_NE(check_error("deploy: {domain: 300, processes: {air: [sink, source]}}\n")
                .find("deploy 'domain' must be a DDS domain id in [0, 230]"),
            std::string::npos);
  EXPECT_NE(check_error("deploy: {vehicle: x, processes: {air: [sink, source]}}\n")
                .find("unknown key 'vehicle' in 'deploy' (did you mean 'vehicle_id'?)"),
            std::string::npos);
  EXPECT_EQ(check_error("deploy: {processes: {air: [sink], ground: [source]}}\n").substr(0, 3), "0: ");
  // Clock and failsafe (docs/dds.md).
  EXPECT_NE(check_error("deploy: {clock: ari, processes: {air: [sink], ground: [source]}}\n")
                .find("deploy 'clock' names unknown process 'ari' (did you mean 'air'?)"),
            std::string::npos);
  EXPECT_NE(check_error("deploy: {failsafe: {action: hover}, processes: {air: [sink], ground: [source]}}\n")
                .find("deploy failsafe 'action' must be hold or land, got 'hover'"),
            std::string::npos);
  EXPECT_NE(check_error("deploy: {failsafe: {timeout_s: 0.1, heartbeat_period_s: 0.08}, processes: {air: [sink], "
                        "ground: [source]}}\n")
                .find("'heartbeat_period_s' must be at most half of 'timeout_s'"),
            std::string::npos);
  EXPECT_NE(check_error("deploy: {failsafe: {node: snk}, processes: {air: [sink], ground: [source]}}\n")
                .find("deploy failsafe 'node' names unknown node 'snk' (did you mean 'sink'?)"),
            std::string::npos);
  EXPECT_NE(check_error("deploy: {failsafe: {link_inputs: [sorce.link]}, processes: {air: [sink], ground: [source]}}\n")
                .find("deploy failsafe 'link_inputs' names unknown node 'sorce' (did you mean 'source'?)"),
            std::string::npos);
  EXPECT_NE(check_error("deploy: {failsafe: {link_inputs: [sink.in]}, processes: {air: [sink], ground: [source]}}\n")
                .find("deploy failsafe 'link_inputs' sink.in takes osprey.msg.Vector; it must be an input of type "
                      "osprey.msg.Scalar"),
            std::string::npos);
  EXPECT_NE(check_error("deploy: {failsafe: {command: sink.resume}, processes: {air: [sink], ground: [source]}}\n")
                .find("node 'sink' (plugin 'mock_sink') has no input port 'resume'"),
            std::string::npos);
  EXPECT_NE(check_error("deploy: {failsafe: {link_inputs: source.link}, processes: {air: [sink], ground: [source]}}\n")
                .find("deploy failsafe 'link_inputs' must be a list of inputs: [NODE.PORT, ...]"),
            std::string::npos);
  EXPECT_NE(check_error("deploy: {failsafe: {timeout: 1}, processes: {air: [sink], ground: [source]}}\n")
                .find("unknown key 'timeout' in deploy 'failsafe' (did you mean 'timeout_s'?)"),
            std::string::npos);
  EXPECT_EQ(check_error("deploy: {clock: air, failsafe: {timeout_s: 0.5, action: land}, processes: {air: [sink], "
                        "ground: [source]}}\n")
                .substr(0, 3),
            "0: ");
}

TEST(DdsDeploy, AReplacingConnectionTakesTheIncludedOnesPlace) {
  test::TempDir dir;
  dir.write("base.yaml", R"(osprey: 1
nodes:
  - {name: source, plugin: mock_source, rate: 10}
  - {name: sink, plugin: mock_sink, rate: 10}
connections:
  - {from: source.out, to: sink.in}
)");
  const auto ok = dir.write("g.yaml", R"(osprey: 1
include: [base.yaml]
nodes:
  - {name: other, plugin: mock_source, rate: 10}
connections:
  - {from: other.out, to: sink.in, replace: true}
)");
  const auto r = test::run_cli("check " + ok.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const auto bad = dir.write("bad.yaml", R"(osprey: 1
include: [base.yaml]
nodes:
  - {name: other, plugin: mock_sink, rate: 10}
connections:
  - {from: source.out, to: other.in, replace: true}
)");
  const auto b = test::run_cli("check " + bad.string());
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_NE(b.output.find("has 'replace: true' but no earlier connection goes into other.in"), std::string::npos)
      << b.output;
}

}  // namespace
}  // namespace osprey
