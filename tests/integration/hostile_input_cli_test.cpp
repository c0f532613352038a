// Hostile input that a fixture file cannot express (docs/limits.md): FIFOs and devices in place of
// every input format, a topic nobody writes, and a plugin exception that outlives its library.
// Fixtures for the rest are in tests/invalid/.
#include <sys/stat.h>

#include <gtest/gtest.h>
#include <chrono>
#include <string>

#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/standalone_context.hpp"
#include "osprey/families/dynamics_model.hpp"
#include "test_support.hpp"

namespace osprey::test {
namespace {

namespace fs = std::filesystem;

/// A FIFO nobody writes: reading it would block forever.
fs::path make_fifo(const TempDir& dir, const std::string& name) {
  const fs::path p = dir.path() / name;
  EXPECT_EQ(::mkfifo(p.c_str(), 0600), 0) << p;
  return p;
}

void expect_refused(const std::string& args, const std::string& fragment) {
  const auto start = std::chrono::steady_clock::now();
  const auto r = run_cli(args);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
  EXPECT_NE(r.output.find(fragment), std::string::npos) << args << "\n" << r.output;
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(20)) << args;
}

TEST(HostileInput, AFifoInPlaceOfAnyInputIsRefusedByNameWithoutWaiting) {
  TempDir dir;
  const fs::path fifo = make_fifo(dir, "input.yaml");
  const std::string named = "'" + fifo.string() + "' is a FIFO";
  const std::string camera = source_path("configs/cameras/firefly_640x480.yaml").string();
  const std::string markers = source_path("configs/markers/paper_bottle.yaml").string();
  expect_refused("check " + fifo.string(), named + ", not a graph file");
  expect_refused("solve " + fifo.string(), named + ", not a problem file");
  expect_refused("model info --model " + fifo.string(), named + ", not a model file");
  expect_refused("scenario " + fifo.string(), named + ", not a scenario file");
  expect_refused("vision detect --camera " + camera + " --markers " + fifo.string() + " x.png",
                 named + ", not a marker set file");
  expect_refused("vision detect --camera " + fifo.string() + " --markers " + markers + " x.png",
                 named + ", not a camera calibration file");

  const fs::path graph = dir.write("graph.yaml", "osprey: 1\ninclude: [input.yaml]\nnodes: []\n");
  expect_refused("check " + graph.string(), "graph.yaml:2:11: " + named + ", not a graph file");
  const fs::path fifo_urdf = make_fifo(dir, "robot.urdf");
  const fs::path model = dir.write("model.yaml", "urdf: robot.urdf\nbase_link: base_link\ntip_link: base_link\n");
  expect_refused("model info --model " + model.string(), "'" + fifo_urdf.string() + "' is a FIFO, not a URDF file");
}

TEST(HostileInput, ADeviceAsAGraphIsRefusedNotReadUntilMemoryRunsOut) {
  expect_refused("check /dev/zero", "'/dev/zero' is a character device, not a graph file");
  expect_refused("model info --model /dev/zero", "'/dev/zero' is a character device, not a model file");
}

TEST(HostileInput, NumericOptionsAreFiniteAndBounded) {
  const std::string graph = source_path("configs/graphs/demo_mock.yaml").string();
  for (const char* duration : {"1e12", "1e300", "nan", "inf", "-1", "0"})
    expect_refused("run " + graph + " --duration " + duration,
                   std::string("--duration: expected seconds in (0, 3.15576e+07], got '") + duration + "'");
  expect_refused("echo osprey/x --count -1", "--count: expected an integer in [1, 1000000000], got '-1'");
  expect_refused("echo osprey/x --timeout nan", "--timeout: expected seconds in [0, 86400], got 'nan'");
  expect_refused("topics --wait inf", "--wait: expected seconds in [0, 60], got 'inf'");
  expect_refused("solve " + source_path("configs/problems/hover_step.yaml").string() + " --max-iterations 1e300",
                 "--max-iterations: expected an integer in [0, 1000000000], got '1e300'");
  expect_refused("scenario " + source_path("configs/scenarios/mock_pick_sweep.yaml").string() + " --runs 1e12",
                 "--runs: expected an integer in [1, 100000], got '1e12'");
}

TEST(HostileInput, EchoOfATopicNobodyWritesTimesOut) {
  const auto start = std::chrono::steady_clock::now();
  const auto r = run_cli("echo osprey/hostile_input_test/nobody --type osprey.msg.Vector --count 1 --timeout 1");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("error: no sample on topic 'osprey/hostile_input_test/nobody' for 1 s (0 of 1 received)"),
            std::string::npos)
      << r.output;
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(15));
}

// The exception thrown by the plugin's code (its vtable and what() live in the plugin library) is
// caught only after the loader and every plugin object are gone: the library must still be there.
TEST(HostileInput, APluginExceptionOutlivesThePluginsLoader) {
  std::string message;
  try {
    PluginLoader loader(PluginLoader::default_search_path());
    StandaloneContext context(loader, "test");
    Value spec = Value::make_map();
    spec.set("plugin", Value::from_string("quadrotor_arm"));
    Value params = Value::make_map();
    params.set("model", Value::from_string(source_path("tests/data/models/zero_thrust.yaml").string()));
    spec.set("params", std::move(params));
    context.create<DynamicsModel>(spec);
  } catch (const InputError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("'thrust_constant' must be > 0, got 0"), std::string::npos) << message;
}

}  // namespace
}  // namespace osprey::test
