// Core framework benchmarks: graph loading, intra-process port delivery, sim-time executor
// overhead. What each measures and its target: bench/README.md.
#include <benchmark/benchmark.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "bench_support.hpp"
#include "osprey/core/graph.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/runtime.hpp"
#include "osprey/messages/vector.hpp"
#include "osprey/port.hpp"

#ifndef OSPREY_BENCH_PLUGIN_DIR
#error "OSPREY_BENCH_PLUGIN_DIR must be defined by the build"
#endif

namespace {
namespace fs = std::filesystem;
using osprey::bench::elapsed_ns;
using osprey::bench::SteadyClock;
using osprey::bench::thread_cpu_ns;

/// A graph file written once into the temp directory for one benchmark run, removed afterwards.
class TempGraph {
 public:
  TempGraph(const std::string& stem, const std::string& yaml)
      : path_(fs::temp_directory_path() / (stem + "_" + std::to_string(::getpid()) + ".yaml")) {
    std::ofstream out(path_);
    out << yaml;
    if (!out) throw std::runtime_error("cannot write " + path_.string());
  }
  ~TempGraph() {
    std::error_code ec;
    fs::remove(path_, ec);
  }
  TempGraph(const TempGraph&) = delete;
  TempGraph& operator=(const TempGraph&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

/// `pairs` mock_source -> mock_sink pairs (2 * pairs nodes), each at `rate_hz`.
std::string source_sink_pairs_yaml(int pairs, double rate_hz, double duration_s) {
  std::string y = "osprey: 1\nname: bench_pairs\nseed: 1\nduration: " + std::to_string(duration_s) + "\nnodes:\n";
  const std::string rate = std::to_string(rate_hz);
  for (int i = 0; i < pairs; ++i) {
    const std::string k = std::to_string(i);
    y += "  - {name: src" + k + ", plugin: mock_source, rate: " + rate +
         ", params: {size: 3, waveform: sine, amplitude: 0.5, offset: 1.0}}\n";
    y += "  - {name: sink" + k + ", plugin: mock_sink, rate: " + rate + ", params: {expect_min_messages: 0}}\n";
  }
  y += "connections:\n";
  for (int i = 0; i < pairs; ++i) {
    const std::string k = std::to_string(i);
    y += "  - {from: src" + k + ".out, to: sink" + k + ".in, depth: 4}\n";
  }
  return y;
}

/// `count` unconnected nodes of `plugin`, each at `rate_hz`.
std::string independent_nodes_yaml(const std::string& plugin, int count, double rate_hz, double duration_s) {
  std::string y =
      "osprey: 1\nname: bench_" + plugin + "\nseed: 1\nduration: " + std::to_string(duration_s) + "\nnodes:\n";
  for (int i = 0; i < count; ++i)
    y += "  - {name: n" + std::to_string(i) + ", plugin: " + plugin + ", rate: " + std::to_string(rate_hz) + "}\n";
  return y;
}

/// No stderr sink, nothing written: the benchmarks measure the framework, not the terminal.
osprey::RunOptions quiet_options() {
  osprey::RunOptions o;
  o.log_to_stderr = false;
  o.log_level = "warn";
  return o;
}

/// The host's search path plus the bench plugins (<exe dir>/../bench/plugins, then the build-time
/// directory as a fallback), so the benchmark runs from any working directory.
std::vector<fs::path> bench_search_path() {
  std::vector<fs::path> path = osprey::PluginLoader::default_search_path();
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) path.push_back(exe.parent_path() / ".." / "bench" / "plugins");
  path.emplace_back(OSPREY_BENCH_PLUGIN_DIR);
  return path;
}

// ---------------------------------------------------------------------------------------------
// BM_GraphLoad/<nodes>[/cold]: parse_graph + validate_graph + Runtime construction and destruction.
// Warm: one PluginLoader for all iterations (libraries dlopen'ed once, as in a long-lived host).
// Cold: a new PluginLoader per iteration (search path, dlopen, descriptor checks, dlclose).

void graph_load(benchmark::State& state, int nodes, bool cold) {
  try {
    const TempGraph file("osprey_bench_graph_load_" + std::to_string(nodes),
                         source_sink_pairs_yaml(nodes / 2, 100.0, 1.0));
    std::unique_ptr<osprey::PluginLoader> warm;
    if (!cold) warm = std::make_unique<osprey::PluginLoader>(osprey::PluginLoader::default_search_path());
    std::size_t instantiated = 0;
    for (auto _ : state) {
      std::unique_ptr<osprey::PluginLoader> fresh;
      if (cold) fresh = std::make_unique<osprey::PluginLoader>(osprey::PluginLoader::default_search_path());
      osprey::PluginLoader& loader = cold ? *fresh : *warm;
      osprey::GraphSpec spec = osprey::parse_graph(file.path());
      osprey::ValidatedGraph graph = osprey::validate_graph(std::move(spec), loader);
      instantiated = graph.nodes.size();
      osprey::Runtime runtime(std::move(graph), loader, quiet_options());
      benchmark::DoNotOptimize(&runtime);
      // runtime, then the fresh loader (cold), are destroyed here, inside the timed region.
    }
    if (instantiated != static_cast<std::size_t>(nodes)) {
      state.SkipWithError("the generated graph has the wrong number of nodes");
      return;
    }
    state.counters["nodes"] = static_cast<double>(nodes);
    state.SetItemsProcessed(state.iterations() * nodes);  // items = nodes instantiated
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}

// ---------------------------------------------------------------------------------------------
// BM_PortDelivery[/with_alloc]: one message from an OutputPort<Vector> to its one connected
// InputPort<Vector> and taken by the reader; no executor, same thread.

void BM_PortDelivery(benchmark::State& state) {
  osprey::PortOwner writer, reader;
  osprey::OutputPort<osprey::msg::Vector> out{writer, "out"};
  osprey::InputPort<osprey::msg::Vector> in{reader, "in"};
  out.connect(in);
  auto message = std::make_shared<osprey::msg::Vector>();
  message->data = {1.0, 2.0, 3.0};
  const std::shared_ptr<const osprey::msg::Vector> published = std::move(message);
  for (auto _ : state) {
    out.publish(published);  // pre-allocated: measures delivery only
    auto got = in.take();
    benchmark::DoNotOptimize(got.get());
  }
  if (in.received() != static_cast<std::uint64_t>(state.iterations())) state.SkipWithError("messages were lost");
  state.SetItemsProcessed(state.iterations());
}

void BM_PortDeliveryWithAlloc(benchmark::State& state) {
  osprey::PortOwner writer, reader;
  osprey::OutputPort<osprey::msg::Vector> out{writer, "out"};
  osprey::InputPort<osprey::msg::Vector> in{reader, "in"};
  out.connect(in);
  osprey::Time t = 0;
  for (auto _ : state) {
    // What a publishing node does each step (cf. mock_source): allocate, fill, publish.
    auto m = std::make_shared<osprey::msg::Vector>();
    m->stamp = ++t;
    m->data.assign(3, 1.0);
    out.publish(std::move(m));
    auto got = in.take();
    benchmark::DoNotOptimize(got.get());
  }
  if (in.received() != static_cast<std::uint64_t>(state.iterations())) state.SkipWithError("messages were lost");
  state.SetItemsProcessed(state.iterations());
}

// ---------------------------------------------------------------------------------------------
// BM_ExecutorTick[/variant]: Runtime::run() of a sim-time graph; only run() is timed (a Runtime
// runs once, so each iteration validates and constructs a new one with the timer paused).
// run() includes activate/deactivate and building the RunResult, amortized over all node steps.

void executor_tick(benchmark::State& state, const std::string& yaml) {
  try {
    const TempGraph file("osprey_bench_executor", yaml);
    osprey::PluginLoader loader(bench_search_path());
    const osprey::GraphSpec spec = osprey::parse_graph(file.path());
    std::uint64_t node_steps = 0;
    std::uint64_t steps_per_run = 0;
    double run_wall_ns = 0.0, run_cpu_ns = 0.0;
    for (auto _ : state) {
      state.PauseTiming();
      auto runtime = std::make_unique<osprey::Runtime>(osprey::validate_graph(spec, loader), loader, quiet_options());
      state.ResumeTiming();
      const auto begin = SteadyClock::now();
      const double cpu_begin = thread_cpu_ns();
      const osprey::RunResult result = runtime->run();
      const double cpu_end = thread_cpu_ns();
      const auto end = SteadyClock::now();
      state.PauseTiming();
      run_wall_ns += elapsed_ns(begin, end);
      run_cpu_ns += cpu_end - cpu_begin;
      std::uint64_t steps = 0;
      for (const auto& n : result.nodes) steps += n.steps;
      node_steps += steps;
      steps_per_run = steps;
      runtime.reset();
      state.ResumeTiming();
      if (!result.success) {
        state.SkipWithError(("run failed: " + result.stop_reason).c_str());
        break;
      }
    }
    if (node_steps == 0) return;
    state.SetItemsProcessed(static_cast<std::int64_t>(node_steps));  // items = node steps
    // CPU time, like items_per_second (= 1e9 / ns_per_node_step); robust to other processes.
    state.counters["ns_per_node_step"] = run_cpu_ns / static_cast<double>(node_steps);
    state.counters["wall_ns_per_node_step"] = run_wall_ns / static_cast<double>(node_steps);
    state.counters["node_steps_per_run"] = static_cast<double>(steps_per_run);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}

constexpr int kExecutorNodes = 50;
constexpr double kExecutorRateHz = 1000.0;
constexpr double kExecutorDurationS = 2.0;  // 50 nodes * 1 kHz * 2 s = 100000 node steps per run

// Pure executor overhead: 50 bench_noop nodes (step only increments a counter).
void BM_ExecutorTick(benchmark::State& state) {
  executor_tick(state, independent_nodes_yaml("bench_noop", kExecutorNodes, kExecutorRateHz, kExecutorDurationS));
}

// Registered in this order, with exact names (BM_GraphLoad/<nodes> and BM_GraphLoad/<nodes>/cold
// carry the size before the variant, which BENCHMARK()->Arg() cannot express).
[[maybe_unused]] const bool kRegistered = [] {
  for (int nodes : {50}) {
    const std::string base = "BM_GraphLoad/" + std::to_string(nodes);
    benchmark::RegisterBenchmark(base.c_str(), [nodes](benchmark::State& s) {
      graph_load(s, nodes, false);
    })->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((base + "/cold").c_str(), [nodes](benchmark::State& s) {
      graph_load(s, nodes, true);
    })->Unit(benchmark::kMillisecond);
  }
  benchmark::RegisterBenchmark("BM_PortDelivery", BM_PortDelivery)->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("BM_PortDelivery/with_alloc", BM_PortDeliveryWithAlloc)->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("BM_ExecutorTick", BM_ExecutorTick)->Unit(benchmark::kMillisecond);
  // The same 50 nodes with real plugins, for comparison with bench_noop.
  benchmark::RegisterBenchmark("BM_ExecutorTick/mock_sink", [](benchmark::State& s) {
    executor_tick(s, independent_nodes_yaml("mock_sink", kExecutorNodes, kExecutorRateHz, kExecutorDurationS));
  })->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_ExecutorTick/mock_pairs", [](benchmark::State& s) {
    executor_tick(s, source_sink_pairs_yaml(kExecutorNodes / 2, kExecutorRateHz, kExecutorDurationS));
  })->Unit(benchmark::kMillisecond);
  return true;
}();

}  // namespace
