// Instantiates a validated graph and runs it on the sim-time or real-time executor.
//
// Sim time (lockstep): the executor keeps each node's next release time in integer nanoseconds
// (k * period, no drift). At each instant it steps every due node once, in the graph's step
// order: topological over connections (writers before readers), ties and cycles broken by
// declaration order. A message published at t is visible to readers stepped later at t. The run
// covers [0, duration): a 1 s run of a 100 Hz node has 100 steps, at 0, 10, ..., 990 ms.
//
// Real time: one thread per node, released at its period on the steady clock; a step that ends
// after the next release counts as an overrun, and missed releases are skipped. Per node: steps,
// overruns, worst-case step latency (release to end of step).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "osprey/core/faults.hpp"
#include "osprey/core/graph.hpp"
#include "osprey/value.hpp"

namespace osprey {

class PluginLoader;
class Component;

struct RunOptions {
  bool real_time = false;
  std::optional<double> duration_s;                    ///< overrides the graph's
  std::filesystem::path output_dir;                    ///< empty: nothing written
  std::string log_level = "info";                      ///< default level of every node's logger
  std::map<std::string, std::string> node_log_levels;  ///< from the CLI, override the graph's
  bool log_to_stderr = true;
  /// The deployed process this runtime is (graph `deploy:`, docs/dds.md): the graph holds only its
  /// nodes, and its bridges become DDS writers and readers. Empty: no DDS at all.
  std::string process;
  /// DDS network config (configs/dds/*.yaml); empty: the built-in loopback-only config.
  std::filesystem::path dds_config;
};

struct NodeStats {
  std::string name;
  std::string plugin;
  std::uint64_t steps = 0;
  std::uint64_t overruns = 0;
  double worst_latency_s = 0.0;  ///< real time only
  double mean_step_s = 0.0;      ///< real time only
};

/// What the run's logs kept and lost (docs/reliability.md, "Write errors").
struct LogReport {
  /// A file could not be created or written, or rows were not recorded: `errors` says what.
  bool incomplete = false;
  std::uint64_t rows_written = 0;       ///< recorded CSV rows on disk
  std::uint64_t rows_write_failed = 0;  ///< rows lost to a file that could not be written
  std::uint64_t rows_buffer_full = 0;   ///< rows dropped because the recorder's writer fell behind
  std::uint64_t log_lines_dropped = 0;  ///< text-log lines dropped because the logging thread fell behind
  /// Every problem, in order; the first write error was reported when it happened.
  std::vector<std::string> errors;
};

struct RunResult {
  bool success = true;
  /// "duration reached", a node's request, the failure, or "stopped by SIGINT at t = 1.234 s"
  std::string stop_reason;
  std::string failed_node;  ///< empty unless a node failed
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  bool real_time = false;
  std::vector<NodeStats> nodes;
  Value reports = Value::make_map();  ///< {node: {key: value}} from Context::report
  LogReport logs;
  /// The graph's injected faults (`faults:`, `--fault`) and what each did, in the graph's order.
  std::vector<FaultRecord> faults;
};

class Runtime {
 public:
  /// Creates, checks and configures every node, connects ports and opens the recorder.
  /// Throws InputError (bad input found by a plugin) or std::runtime_error (plugin failure),
  /// both naming the node.
  Runtime(ValidatedGraph graph, PluginLoader& loader, RunOptions options);
  ~Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  /// Activates, runs to the end (duration, a stop request or a failure), deactivates, and
  /// flushes and closes the recorded log.
  RunResult run();
  /// Asks the run to stop, from any thread (a signal's watcher): the executor stops after the
  /// step in progress, the nodes deactivate, the logs are flushed. The stop reason becomes
  /// "CAUSE at t = T s" (the run's clock), unless an earlier reason stands. Before run(): the run
  /// stops at its start.
  void request_stop(const std::string& cause);

  const ValidatedGraph& graph() const;
  /// The node named `name` (for tests and tools), or nullptr.
  Component* node(const std::string& name) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// `osprey check`'s dry run: creates every node and configures it as the Runtime constructor does
/// (DoConfigure, member ports against the descriptor; the same errors), but activates nothing,
/// opens no DDS, recorder or output folder (Context::output_dir() is empty), and destroys the
/// nodes again. Components open devices in DoActivate, never in DoConfigure (docs/plugins.md).
void configure_dry_run(const ValidatedGraph& graph, PluginLoader& loader, const RunOptions& options);

/// {"graph", "success", "stop_reason", "logs_incomplete", "sim_time_s", "wall_time_s", "nodes": [...],
/// "reports", "logs": {...}}, and with injected faults "faults": [{"node", "port", "kind", "at_s",
/// "duration_s", "where", "fired", "fired_at_s", "affected"}, ...].
std::string run_result_to_json(const RunResult& result, const std::string& graph_name);

/// The run's summary.json: graph, success, stop_reason, logs_incomplete, sim_time_s, wall_time_s, then every
/// `summary:` entry of the graph (KEY: the report NODE.REPORT, null when the node did not report
/// it). `text` receives the same as "KEY: value" lines for people.
std::string run_summary_to_json(const RunResult& result, const GraphSpec& spec, std::string* text = nullptr);

}  // namespace osprey
