#include "osprey/core/runtime.hpp"

#include "../dds/deployment.hpp"
#include "executors.hpp"
#include "node_set.hpp"
#include "osprey/core/limits.hpp"
#include "osprey/core/recorder.hpp"
#include "osprey/format.hpp"
#include "run_context.hpp"

namespace osprey {
namespace {

/// The state the contexts of one run share, and its log sinks.
void prepare(run::Shared& shared, const ValidatedGraph& graph, PluginLoader& loader, const RunOptions& options) {
  shared.real_time = options.real_time;
  shared.seed = graph.spec.seed;
  shared.loader = &loader;
  shared.output_dir = options.output_dir.string();
  run::open_log_sinks(shared, options);
}

}  // namespace

struct Runtime::Impl {
  ValidatedGraph graph;
  RunOptions options;
  run::Shared shared;
  std::unique_ptr<run::NodeSet> nodes;
  std::unique_ptr<Recorder> recorder;
  std::unique_ptr<dds::Deployment> deployment;  // before the nodes go: its readers deliver into inputs
  bool activated = false;

  void open_recorder();
  /// False (with the failure in `result`) when a node fails to activate.
  bool activate_all(RunResult& result);
  void deactivate_all(RunResult& result);
  void collect(RunResult& result);
  /// Closes the recorded log and osprey.log's buffer; what they kept goes to `result.logs`.
  void finish_logs(RunResult& result);
};

Runtime::Runtime(ValidatedGraph graph, PluginLoader& loader, RunOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.graph = std::move(graph);
  m.options = std::move(options);
  prepare(m.shared, m.graph, loader, m.options);
  m.nodes = std::make_unique<run::NodeSet>(m.graph, loader, m.shared, m.options, true);
  m.nodes->connect(m.graph.spec.connections);
  if (!m.options.process.empty() && m.graph.spec.deploy)
    m.deployment = std::make_unique<dds::Deployment>(m.graph, *m.nodes, m.shared, m.options);
  m.open_recorder();
}

void Runtime::Impl::open_recorder() {
  if (options.output_dir.empty() || graph.recorded.empty() || shared.output_failed) return;
  RecorderOptions ro;
  ro.on_write_error = [this](const std::string& message) { shared.log_problem("recorder: " + message); };
  ro.on_notice = [this](const std::string& message) { shared.log_logger->info("recorder: {}", message); };
  const std::string& format = graph.spec.record_format;
  ro.csv = format != "mcap";
  if (format == "mcap" || format == "both") {
    ro.mcap_file = options.output_dir / "log.mcap";
    ro.mcap_compression = mcap::parse_compression(graph.spec.record_compression, "'record.compression'");
  }
  recorder = std::make_unique<Recorder>(options.output_dir / "log", std::move(ro));
  // A faulted output is recorded as its readers see it (NodeSet::output: its gate's).
  for (const PortRef& r : graph.recorded) recorder->add(nodes->output(r), r.str());
}

Runtime::~Runtime() {
  Impl& m = *impl_;
  RunResult ignored;
  m.deactivate_all(ignored);
  m.deployment.reset();
  m.recorder.reset();
  m.nodes.reset();
}

const ValidatedGraph& Runtime::graph() const { return impl_->graph; }

Component* Runtime::node(const std::string& name) const {
  for (const run::Node& n : impl_->nodes->nodes())
    if (n.resolved->spec->name == name) return n.component.get();
  return nullptr;
}

bool Runtime::Impl::activate_all(RunResult& result) {
  for (int i : graph.step_order) {
    run::Node& n = nodes->at(i);
    try {
      n.component->activate();
    } catch (const std::exception& e) {
      result.success = false;
      result.failed_node = n.resolved->spec->name;
      result.stop_reason = run::describe(n) + " failed to activate: " + e.what();
      activated = true;
      deactivate_all(result);
      return false;
    }
  }
  activated = true;
  return true;
}

void Runtime::Impl::deactivate_all(RunResult& result) {
  if (!activated) return;
  activated = false;
  for (auto it = graph.step_order.rbegin(); it != graph.step_order.rend(); ++it) {
    run::Node& n = nodes->at(*it);
    try {
      n.component->deactivate();
    } catch (const std::exception& e) {
      if (result.success) {
        result.success = false;
        result.failed_node = n.resolved->spec->name;
        result.stop_reason = run::describe(n) + " failed to deactivate: " + e.what();
      }
    }
  }
  if (recorder) recorder->flush();
}

void Runtime::Impl::collect(RunResult& result) {
  for (const run::Node& n : nodes->nodes()) {
    NodeStats stats = n.stats;
    if (stats.steps > 0) stats.mean_step_s = n.total_step_s / static_cast<double>(stats.steps);
    result.nodes.push_back(stats);
  }
  {
    std::lock_guard lock(shared.mutex);
    result.reports = shared.reports;
  }
  if (deployment) result.reports.set("dds", deployment->report());
  result.faults = nodes->fault_records();
}

void Runtime::Impl::finish_logs(RunResult& result) {
  LogReport& logs = result.logs;
  if (recorder) {
    const RecorderStatus s = recorder->close();
    logs.rows_written = s.rows_written;
    logs.rows_write_failed = s.rows_write_failed;
    logs.rows_buffer_full = s.rows_buffer_full;
  }
  // Every line logged so far written and osprey.log synced; a failure becomes a problem.
  shared.log_logger->flush();
  if (!shared.text_log.drain()) shared.log_problem("the logging thread did not write its queued lines within 5 s");
  logs.log_lines_dropped = shared.text_log.dropped();
  if (logs.log_lines_dropped > 0)
    shared.log_problem(std::to_string(logs.log_lines_dropped) + " text-log line(s) dropped: more than " +
                       std::to_string(run::TextLog::kQueueLines) + " were waiting for the logging thread");
  // A problem reported just now is logged too: wait for it.
  shared.text_log.drain();
  logs.errors = shared.log_problems();
  const std::uint64_t lost = logs.rows_write_failed + logs.rows_buffer_full;
  logs.incomplete = shared.output_failed || lost > 0 || !logs.errors.empty();
}

void Runtime::request_stop(const std::string& cause) {
  run::Shared& shared = impl_->shared;
  shared.request_stop(false, cause + " at t = " + format_fixed(to_seconds(shared.now()), 3) + " s");
}

void configure_dry_run(const ValidatedGraph& graph, PluginLoader& loader, const RunOptions& options) {
  RunOptions dry = options;
  dry.output_dir.clear();  // writes nothing
  dry.process.clear();     // no DDS
  run::Shared shared;
  prepare(shared, graph, loader, dry);
  const run::NodeSet nodes(graph, loader, shared, dry);
}

RunResult Runtime::run() {
  Impl& m = *impl_;
  const std::optional<double> duration = m.options.duration_s ? m.options.duration_s : m.graph.spec.duration_s;
  if (!duration)
    throw InputError(m.graph.spec.file.string() +
                     ": no run duration; give 'duration: SECONDS' in the graph or --duration");
  if (!(*duration > 0 && *duration <= limits::kMaxRunSeconds))
    throw InputError(m.graph.spec.file.string() + ": run duration " + format_significant(*duration) +
                     " s is outside (0, " + format_significant(limits::kMaxRunSeconds) + "] s (one year)");
  const Time end = from_seconds(*duration);

  const auto wall_start = run::SteadyClock::now();
  RunResult result;
  result.real_time = m.options.real_time;
  m.shared.start = run::SteadyClock::now();
  if (!m.activate_all(result)) {
    m.finish_logs(result);
    return result;
  }
  m.shared.start = run::SteadyClock::now();
  if (m.deployment) {
    if (std::string failure = m.deployment->start_clock(); !failure.empty()) {
      result.success = false;
      result.stop_reason = std::move(failure);
      m.deactivate_all(result);
      m.finish_logs(result);
      return result;
    }
  }
  RunResult r = m.options.real_time ? run::run_real_time(m.graph, *m.nodes, m.shared, end)
                                    : run::run_sim(m.graph, *m.nodes, m.shared, end);
  result.success = r.success;
  result.failed_node = r.failed_node;
  result.stop_reason = r.stop_reason;
  result.sim_time_s = r.sim_time_s;
  m.deactivate_all(result);
  m.finish_logs(result);
  result.wall_time_s = std::chrono::duration<double>(run::SteadyClock::now() - wall_start).count();
  m.collect(result);
  return result;
}

}  // namespace osprey
