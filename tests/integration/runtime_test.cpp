// Whole graphs of mocks through the real loader and executor.
#include <gtest/gtest.h>

#include <cstdlib>

#include "../support/graph_run.hpp"
#include "../support/same_logs.hpp"
#include "osprey/core/graph.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/recorder.hpp"
#include "osprey/core/runtime.hpp"
#include "test_support.hpp"

namespace osprey::test {
namespace {

TEST(Runtime, SimTimeStepsEachNodeAtItsRate) {
  TempDir dir;
  const auto g = dir.write("g.yaml", R"(
duration: 1.0
nodes:
  - {name: fast, plugin: mock_source, rate: 100}
  - {name: slow, plugin: mock_source, rate: 30}
  - {name: sink, plugin: mock_sink, rate: 100}
connections:
  - {from: fast.out, to: sink.in}
)");
  const RunResult r = run_graph(g);
  ASSERT_TRUE(r.success) << r.stop_reason;
  EXPECT_EQ(r.stop_reason, "duration reached");
  std::map<std::string, std::uint64_t> steps;
  for (const auto& n : r.nodes) steps[n.name] = n.steps;
  EXPECT_EQ(steps["fast"], 100u);  // t = 0, 10 ms, ..., 990 ms
  EXPECT_EQ(steps["slow"], 30u);
  EXPECT_EQ(steps["sink"], 100u);
  // The writer steps before its reader at each instant, so every message arrives the same tick.
  EXPECT_EQ(report(r, "sink", "received").as_int(), 100);
  EXPECT_EQ(report(r, "sink", "dropped").as_int(), 0);
}

TEST(Runtime, StepOrderIsTopologicalThenDeclaration) {
  TempDir dir;
  // The sink is declared first but reads from the source: it must step after it.
  const auto g = dir.write("g.yaml", R"(
duration: 0.1
nodes:
  - {name: sink, plugin: mock_sink, rate: 100, params: {expect_min_messages: 10}}
  - {name: src, plugin: mock_source, rate: 100}
connections:
  - {from: src.out, to: sink.in}
)");
  ValidatedGraph graph = validate_graph(parse_graph(g), built_plugin_loader());
  ASSERT_EQ(graph.step_order.size(), 2u);
  EXPECT_EQ(graph.nodes[static_cast<std::size_t>(graph.step_order[0])].spec->name, "src");
  EXPECT_TRUE(run_graph(g).success);
}

TEST(Runtime, StepOrderHoldsAcrossRateGroups) {
  TempDir dir;
  // Reader at 100 Hz declared before its 50 Hz writer, with a third rate in between: at t = 0 all
  // are due and the writer must step first, so the reader has its first message at t = 0.
  const auto g = dir.write("g.yaml", R"(
duration: 1.0
nodes:
  - {name: sink, plugin: mock_sink, rate: 100, params: {stop_after_messages: 1}}
  - {name: other, plugin: mock_source, rate: 30}
  - {name: src, plugin: mock_source, rate: 50}
connections:
  - {from: src.out, to: sink.in}
)");
  const RunResult r = run_graph(g);
  EXPECT_TRUE(r.success);
  EXPECT_NE(r.stop_reason.find("sink: stop_after_messages"), std::string::npos) << r.stop_reason;
  EXPECT_EQ(r.sim_time_s, 0.0);
}

TEST(Runtime, SameSeedGivesByteIdenticalLogsAndOtherSeedDoesNot) {
  TempDir a, b, c;
  const auto graph = source_path("configs/graphs/demo_mock.yaml");
  ASSERT_TRUE(run_graph(graph, {"duration=2"}, a.path()).success);
  ASSERT_TRUE(run_graph(graph, {"duration=2"}, b.path()).success);
  ASSERT_TRUE(run_graph(graph, {"duration=2", "seed=8"}, c.path()).success);
  const std::size_t compared = expect_same_logs(a.path(), b.path());
  EXPECT_GE(compared, 7u);
  // The noisy plant sensor depends on the seed.
  EXPECT_NE(read_file(a.path() / "log" / "plant.sensor.csv"), read_file(c.path() / "log" / "plant.sensor.csv"));
}

TEST(Runtime, RecordedLogReadsBackWithStampsAndFields) {
  TempDir dir, out;
  const auto g = dir.write("g.yaml", R"(
duration: 0.05
nodes:
  - {name: src, plugin: mock_source, rate: 100, params: {size: 2, waveform: script, script: [0.25, -1.5]}}
record: [src.out]
)");
  ASSERT_TRUE(run_graph(g, {}, out.path()).success);
  const TopicLog log = read_topic_log(out.path() / "log" / "src.out.csv");
  ASSERT_EQ(log.columns, (std::vector<std::string>{"stamp", "data.0", "data.1"}));
  ASSERT_EQ(log.rows.size(), 5u);
  EXPECT_EQ(log.rows[1][0], 10'000'000.0);
  EXPECT_EQ(log.rows[0][1], 0.25);
  EXPECT_EQ(log.rows[1][2], -1.5);
  const std::string index = read_file(out.path() / "log" / "topics.csv");
  EXPECT_NE(index.find("src.out,osprey.msg.Vector,src.out.csv"), std::string::npos) << index;
}

TEST(Runtime, NodeStopRequestEndsTheRun) {
  TempDir dir;
  const auto g = dir.write("g.yaml", R"(
duration: 100
nodes:
  - {name: src, plugin: mock_source, rate: 10, params: {stop_after_steps: 7}}
)");
  const RunResult r = run_graph(g);
  EXPECT_TRUE(r.success);
  EXPECT_NE(r.stop_reason.find("src: stop_after_steps reached"), std::string::npos) << r.stop_reason;
  EXPECT_DOUBLE_EQ(r.sim_time_s, 0.6);
}

TEST(Runtime, NestedPluginsAreCreatedAndUsed) {
  TempDir dir;
  const auto g = dir.write("g.yaml", R"(
duration: 1
nodes:
  - name: planner
    plugin: mock_planner
    rate: 10
    params: {horizon: 5, dynamics: {plugin: mock_dynamics, params: {size: 2}}, solver: {plugin: mock_solver, params: {u_constant: 0.5}}}
  - {name: sink, plugin: mock_sink, rate: 10, params: {expect_last: [0.5, 0.5]}}
connections:
  - {from: planner.plan, to: sink.in}
)");
  const RunResult r = run_graph(g);
  ASSERT_TRUE(r.success) << r.stop_reason;
  EXPECT_EQ(report(r, "planner", "solves").as_int(), 10);
}

TEST(Runtime, IncludesOverridesAndEnvironment) {
  TempDir dir;
  dir.write("base.yaml", R"(
nodes:
  - {name: src, plugin: mock_source, rate: 10, params: {offset: 1.0}}
  - {name: sink, plugin: mock_sink, rate: 10}
connections:
  - {from: src.out, to: sink.in}
)");
  ::setenv("OSPREY_TEST_OFFSET", "3.5", 1);
  const auto g = dir.write("top.yaml", R"(
duration: 0.5
include:
  - file: base.yaml
    set: {src.offset: "${OSPREY_TEST_OFFSET}", sink.expect_min_messages: 5}
)");
  // A quoted "${VAR}" takes the type of the variable's value: the constant waveform publishes 3.5.
  EXPECT_TRUE(run_graph(g, {"sink.expect_last=[3.5]"}).success);
  // Inside a longer quoted string it stays a string, which the schema rejects.
  EXPECT_THROW(run_graph(g, {"src.offset=\"x${OSPREY_TEST_OFFSET}\""}), InputError);
  const auto g2 = dir.write("top2.yaml", R"(
duration: 0.5
include:
  - file: base.yaml
    set:
      src.offset: ${OSPREY_TEST_OFFSET}
      sink.expect_last: [4.5]
)");
  const RunResult r = run_graph(g2, {"sink.expect_last=[3.5]"});
  EXPECT_TRUE(r.success) << r.stop_reason;
  const RunResult r2 = run_graph(g2, {"src.offset=2", "sink.expect_last=[2]"});
  EXPECT_TRUE(r2.success) << r2.stop_reason;
  const RunResult bad = run_graph(g2);  // expect_last [4.5] from the include does not match 3.5
  EXPECT_FALSE(bad.success);
  EXPECT_EQ(bad.failed_node, "sink");
}

TEST(Runtime, RealTimeRunsThreadsAndReportsLatency) {
  TempDir dir;
  const auto g = dir.write("g.yaml", R"(
duration: 0.3
nodes:
  - {name: src, plugin: mock_source, rate: 100}
  - {name: sink, plugin: mock_sink, rate: 50}
connections:
  - {from: src.out, to: sink.in, depth: 10}
)");
  const RunResult r = run_graph(g, {}, {}, true);
  ASSERT_TRUE(r.success) << r.stop_reason;
  EXPECT_TRUE(r.real_time);
  for (const auto& n : r.nodes) {
    // Releases are skipped, never doubled: at most duration * rate steps, and on a loaded CI machine
    // at least one.
    EXPECT_GE(n.steps, 1u) << n.name;
    EXPECT_LE(n.steps, n.name == "src" ? 30u : 15u) << n.name;
    EXPECT_GT(n.worst_latency_s, 0.0) << n.name;
  }
  EXPECT_GE(report(r, "sink", "received").as_int(), 1);
}

TEST(Runtime, ExceptionInOneNodeStopsTheGraphCleanly) {
  TempDir dir;
  const auto g = dir.write("g.yaml", R"(
duration: 5
nodes:
  - {name: src, plugin: mock_source, rate: 10, params: {fail_at_s: 1.0}}
  - {name: sink, plugin: mock_sink, rate: 10}
connections:
  - {from: src.out, to: sink.in}
)");
  const RunResult r = run_graph(g);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.failed_node, "src");
  EXPECT_DOUBLE_EQ(r.sim_time_s, 1.0);
  // Every node was deactivated: the sink reported what it received.
  EXPECT_EQ(report(r, "sink", "received").as_int(), 10);
}

TEST(Runtime, ReportingAnUndeclaredKeyFailsTheRun) {
  TempDir dir;
  const auto g = dir.write("g.yaml", "duration: 0.5\nnodes:\n  - {name: u, plugin: test_undeclared_report}\n");
  PluginLoader loader({OSPREY_TEST_PLUGIN_DIR});
  RunOptions options;
  options.log_to_stderr = false;
  Runtime runtime(validate_graph(parse_graph(g), loader), loader, options);
  const RunResult r = runtime.run();
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.failed_node, "u");
  EXPECT_NE(r.stop_reason.find("node 'u' (plugin 'test_undeclared_report') failed to deactivate: node 'u' reports "
                               "'stpes', which its plugin's descriptor does not declare; it declares 'steps'"),
            std::string::npos)
      << r.stop_reason;
  // The declared key before it was kept.
  EXPECT_EQ(report(r, "u", "steps").as_int(), 5);
}

TEST(Runtime, TheDryRunConfiguresEveryNodeAndActivatesNone) {
  TempDir dir;
  // A sink that expects messages fails when it deactivates; a dry run never gets there, and
  // writes nothing even with an output folder in the options.
  const auto g = dir.write("g.yaml", R"(
duration: 1.0
nodes:
  - {name: src, plugin: mock_source, params: {waveform: script, script: [1, 2]}}
  - {name: sink, plugin: mock_sink, params: {expect_min_messages: 1000}}
connections:
  - {from: src.out, to: sink.in}
)");
  PluginLoader& loader = built_plugin_loader();
  const ValidatedGraph graph = validate_graph(parse_graph(g), loader);
  RunOptions options;
  options.log_to_stderr = false;
  options.output_dir = dir.path() / "out";
  EXPECT_NO_THROW(configure_dry_run(graph, loader, options));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out"));
  // A plugin's own input error, with the node's name, as the Runtime constructor reports it.
  const ValidatedGraph bad = validate_graph(parse_graph(g, {"src.script=[]"}), loader);
  std::string dry, run;
  try {
    configure_dry_run(bad, loader, options);
  } catch (const InputError& e) {
    dry = e.what();
  }
  try {
    options.output_dir.clear();
    Runtime runtime(validate_graph(parse_graph(g, {"src.script=[]"}), loader), loader, options);
  } catch (const InputError& e) {
    run = e.what();
  }
  EXPECT_NE(dry.find("node 'src' (plugin 'mock_source'): "), std::string::npos) << dry;
  EXPECT_NE(dry.find("waveform 'script' needs a non-empty 'script' list"), std::string::npos) << dry;
  EXPECT_EQ(dry, run);
}

TEST(Runtime, MissingDurationIsAnInputError) {
  TempDir dir;
  const auto g = dir.write("g.yaml", "nodes:\n  - {name: src, plugin: mock_source}\n");
  EXPECT_THROW(run_graph(g), InputError);
}

}  // namespace
}  // namespace osprey::test
