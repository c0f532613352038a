// The CLI's commands and exit codes, through the real binary.
#include <gtest/gtest.h>

#include "test_support.hpp"

namespace osprey::test {
namespace {

TEST(Cli, VersionPrintsFrameworkAndAbi) {
  const auto r = run_cli("version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("framework ABI 3"), std::string::npos) << r.output;
}

TEST(Cli, HelpExitsZeroAndUnknownCommandExitsTwo) {
  EXPECT_EQ(run_cli("--help").exit_code, 0);
  EXPECT_EQ(run_cli("run --help").exit_code, 0);
  const auto r = run_cli("fly-away");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(run_cli("run").exit_code, 2);
  EXPECT_EQ(run_cli("run /no/such/graph.yaml").exit_code, 2);
}

TEST(Cli, PluginsListsAMockOfEveryFamily) {
  const auto r = run_cli("plugins");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* family :
       {"dynamics_model", "solver", "controller", "estimator", "vision", "hardware_driver", "component"})
    EXPECT_NE(r.output.find(std::string("[") + family + "]"), std::string::npos) << family << "\n" << r.output;
  for (const char* name : {"mock_dynamics", "mock_solver", "mock_controller", "mock_estimator", "mock_vision",
                           "mock_hardware_driver", "mock_source", "mock_sink", "mock_planner"})
    EXPECT_NE(r.output.find(name), std::string::npos) << name;
  // The schema is shown: a parameter with its type, default and range.
  EXPECT_NE(r.output.find("param kp : double = 1"), std::string::npos) << r.output;
}

TEST(Cli, PluginsJsonHasDescriptorFields) {
  const auto r = run_cli("plugins --json --family solver");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\"interface\": \"osprey.Solver\""), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"abi_version\": 3"), std::string::npos);
  EXPECT_EQ(r.output.find("mock_controller"), std::string::npos);
  EXPECT_EQ(run_cli("plugins --family solvers").exit_code, 2);
}

TEST(Cli, CheckAndRunTheDemoGraph) {
  const std::string graph = source_path("configs/graphs/demo_mock.yaml").string();
  const auto check = run_cli("check " + graph);
  EXPECT_EQ(check.exit_code, 0) << check.output;
  EXPECT_NE(check.output.find("7 nodes"), std::string::npos) << check.output;
  TempDir dir;
  const auto run = run_cli("run " + graph + " --duration 2 --out " + dir.path().string() + " --summary " +
                           (dir.path() / "s.json").string() + " --log-level warn");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::string summary = read_file(dir.path() / "s.json");
  EXPECT_NE(summary.find("\"success\": true"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"sim_time_s\": 2.0"), std::string::npos) << summary;
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "log" / "plant.sensor.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "osprey.log"));
}

TEST(Cli, SetOverridesAndBadOverrides) {
  const std::string graph = source_path("configs/graphs/demo_mock.yaml").string();
  // The sink expects at least 100 messages; at 2 s and 200 Hz it gets 400 unless the override
  // raises the bar beyond what arrives, which must then fail the run with exit code 1.
  const auto fail = run_cli("run " + graph + " --duration 1 --set sink.expect_min_messages=100000 --log-level off");
  EXPECT_EQ(fail.exit_code, 1) << fail.output;
  EXPECT_NE(fail.output.find("node 'sink'"), std::string::npos) << fail.output;
  EXPECT_NE(fail.output.find("expectation failed"), std::string::npos) << fail.output;

  const auto typo = run_cli("check " + graph + " --set controller.kpp=3");
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_NE(typo.output.find("did you mean 'kp'"), std::string::npos) << typo.output;
  const auto node = run_cli("check " + graph + " --set controler.kp=3");
  EXPECT_EQ(node.exit_code, 2);
  EXPECT_NE(node.output.find("did you mean 'controller'"), std::string::npos) << node.output;
  const auto range = run_cli("check " + graph + " --set estimator.alpha=3");
  EXPECT_EQ(range.exit_code, 2);
  EXPECT_NE(range.output.find("out of range [0, 1]"), std::string::npos) << range.output;
  EXPECT_EQ(run_cli("check " + graph + " --set planner.solver.u_constant=0.5").exit_code, 0);
  EXPECT_EQ(run_cli("check " + graph + " --set planner.solver.u_konstant=0.5").exit_code, 2);
  EXPECT_EQ(run_cli("check " + graph + " --set noequals").exit_code, 2);
}

TEST(Cli, PluginsListPortsFromMembersAndReportKeys) {
  const auto r = run_cli("plugins --family controller");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("    in  reference : osprey.msg.Vector (required)  — desired state\n"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("    out command : osprey.msg.Vector  — actuator command\n"), std::string::npos);
  EXPECT_NE(r.output.find("    report calls  — steps that computed a command\n"), std::string::npos) << r.output;
  const auto j = run_cli("plugins --json --family controller");
  ASSERT_EQ(j.exit_code, 0) << j.output;
  EXPECT_NE(j.output.find("\"name\": \"reference\",\n"), std::string::npos) << j.output;
  EXPECT_NE(j.output.find("\"reports\": [\n"), std::string::npos) << j.output;
  EXPECT_NE(j.output.find("\"doc\": \"steps that computed a command\""), std::string::npos) << j.output;
}

TEST(Cli, CheckConfiguresTheNodesButOpensNoDevice) {
  // camera_v4l2 checks in DoConfigure that it runs in real time, and opens its device in
  // DoActivate: check finds the first (as run does) and never gets to the second.
  TempDir dir;
  const auto g = dir.write("camera.yaml",
                           "duration: 0.2\nnodes:\n  - name: camera\n    plugin: camera_v4l2\n"
                           "    params: {device: /dev/osprey_no_such_camera, camera: " +
                               source_path("configs/cameras/firefly_640x480.yaml").string() + "}\n");
  const auto sim = run_cli("check " + g.string());
  EXPECT_EQ(sim.exit_code, 2) << sim.output;
  EXPECT_NE(sim.output.find("error: node 'camera' (plugin 'camera_v4l2'): "), std::string::npos) << sim.output;
  EXPECT_NE(sim.output.find("run the graph in real time (--real-time)"), std::string::npos) << sim.output;
  EXPECT_EQ(sim.output, run_cli("run " + g.string()).output);
  const auto real = run_cli("check --real-time " + g.string());
  EXPECT_EQ(real.exit_code, 0) << real.output;
  EXPECT_EQ(real.output.find("osprey_no_such_camera"), std::string::npos) << real.output;
  const auto run = run_cli("run --real-time " + g.string() + " --log-level off");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("cannot open '/dev/osprey_no_such_camera'"), std::string::npos) << run.output;
}

TEST(Cli, CheckRefusesAComponentWhosePortsChangeWhileItConfigures) {
  TempDir dir;
  const auto g = dir.write("g.yaml", "duration: 1\nnodes:\n  - {name: m, plugin: test_port_mismatch}\n");
  const auto r = run_cli("check " + g.string() + " --plugin-path " + OSPREY_TEST_PLUGIN_DIR);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("error: node 'm' (plugin 'test_port_mismatch') has port 'late' that its descriptor does "
                          "not declare"),
            std::string::npos)
      << r.output;
}

TEST(Cli, GraphDotShowsNodesPortsAndConnections) {
  const auto r = run_cli("graph dot " + source_path("configs/graphs/demo_mock.yaml").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.rfind("digraph \"demo_mock\"", 0), 0u) << r.output;
  EXPECT_NE(r.output.find("\"plant\":\"sensor\" -> \"estimator\":\"measurement\""), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("osprey.msg.Vector"), std::string::npos);
}

TEST(Cli, RuntimeFailureIsReportedWithNodeNameAndExitOne) {
  TempDir dir;
  const auto g = dir.write("fail.yaml", R"(
duration: 2
nodes:
  - {name: src, plugin: mock_source, rate: 10, params: {fail_at_s: 0.5}}
  - {name: sink, plugin: mock_sink, rate: 10}
connections:
  - {from: src.out, to: sink.in}
)");
  const auto r = run_cli("run " + g.string() + " --log-level off");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("node 'src' (plugin 'mock_source') failed at t=0.5"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace osprey::test
