// osprey run / check / graph dot.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "numbers.hpp"
#include "osprey/core/graph.hpp"
#include "osprey/core/limits.hpp"
#include "osprey/core/log_file.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/runtime.hpp"
#include "osprey/dds/topic_name.hpp"
#include "osprey/format.hpp"
#include "stop_signals.hpp"

namespace osprey::cli {
namespace fs = std::filesystem;

void add_graph_options(CLI::App& sub, GraphOptions& o) {
  sub.add_option("graph", o.graph, "Graph file (YAML)")->required()->check(CLI::ExistingFile);
  sub.add_option("--set", o.overrides, "Override: NODE.PARAM[.SUB]=VALUE, NODE.rate=HZ, seed=N, duration=S")
      ->take_all();
  sub.add_option("--fault", o.faults,
                 "Inject a fault (repeatable): node=N,kind=K[,port=P][,at=S][,duration=S][,rate=HZ][,periods=N]; "
                 "kinds throw_in_configure, throw_in_step, stall, nan_output, stop_publishing, wrong_rate, delay")
      ->take_all();
  sub.add_option("--plugin-path", o.plugin_path, "Extra plugin directory, searched first");
}

namespace {

struct Loaded {
  std::unique_ptr<PluginLoader> loader;
  ValidatedGraph graph;
};

/// The part of a deployed graph that `process` runs, with the bridges that touch it.
ValidatedGraph select_process(const ValidatedGraph& full, const std::string& process, PluginLoader& loader) {
  ValidatedGraph g = validate_graph(process_spec(full, process), loader);
  for (const Bridge& b : full.bridges)
    if (b.from_process == process || b.to_process == process) g.bridges.push_back(b);
  return g;
}

/// "deployment: domain 0, vehicle 'uav1'; process 'air': a, b; ...; 2 DDS topics: ..."
std::string deployment_text(const ValidatedGraph& g) {
  const DeploySpec& d = *g.spec.deploy;
  std::string out = "deployment: domain " + std::to_string(d.domain) + ", vehicle '" + d.vehicle_id + "'\n";
  for (const auto& [process, nodes] : d.processes) {
    out += "  process '" + process + "':";
    for (const auto& n : nodes) out += " " + n.first;
    out += "\n";
  }
  out += "  " + std::to_string(g.bridges.size()) + " connection(s) between processes over DDS\n";
  for (const Bridge& b : g.bridges)
    out += "    " + b.connection.from.str() + " (" + b.from_process + ") -> " + b.connection.to.str() + " (" +
           b.to_process + "): " + b.topic + " [" + b.type + "; " + dds::to_string(b.connection.qos) + "]\n";
  out += "  heartbeats every " + format_significant(d.failsafe.heartbeat_period_s) +
         " s, one topic per process, a peer is lost after " + format_significant(d.failsafe.timeout_s) + " s\n";
  for (const auto& [process, nodes] : d.processes)
    out += "    process '" + process + "': " + dds::link_topic(g.spec.name, d.vehicle_id, process) + "\n";
  if (!d.clock.empty()) out += "  clock: process '" + d.clock + "' (the others adopt it)\n";
  if (!d.failsafe.node.empty()) out += "  failsafe: node '" + d.failsafe.node + "', action " + d.failsafe.action + "\n";
  if (d.security)
    out += "  security: " + d.security->protection + ", identities in " + d.security->dir.string() +
           " (checked: certificates, key, signed governance and permissions)\n";
  if (d.failsafe.command)
    out += "  resume: osprey mission resume -> " + dds::mission_command_topic(g.spec.name, d.vehicle_id) + " -> " +
           d.failsafe.command->str() + "\n";
  return out;
}

Loaded load(const GraphOptions& o) {
  GraphSpec spec = parse_graph(o.graph, o.overrides, o.faults);
  std::vector<fs::path> path(o.plugin_path.begin(), o.plugin_path.end());
  path.insert(path.end(), spec.plugin_path.begin(), spec.plugin_path.end());
  for (auto& p : PluginLoader::default_search_path()) path.push_back(p);
  Loaded l;
  l.loader = std::make_unique<PluginLoader>(path);
  l.graph = validate_graph(std::move(spec), *l.loader);
  return l;
}

struct RunArgs {
  GraphOptions graph;
  double duration = 0;
  std::string out;
  std::string summary;
  bool real_time = false;
  std::vector<std::string> log_levels;
  std::string process;
  std::string dds_config;
};

RunOptions run_options(const RunArgs& a, Loaded& l) {
  RunOptions options;
  options.real_time = a.real_time;
  if (!a.dds_config.empty() && a.process.empty()) throw InputError("--dds-config needs --process");
  if (!a.process.empty()) {
    l.graph = select_process(l.graph, a.process, *l.loader);
    options.process = a.process;
    options.dds_config = a.dds_config;
    // Processes of a deployment meet on the wall clock: each runs in real time.
    if (!options.real_time)
      std::cerr << "process '" << a.process << "' runs in real time (deployed processes share the wall clock)\n";
    options.real_time = true;
  }
  if (a.duration > 0) options.duration_s = a.duration;
  options.output_dir = a.out;
  for (const std::string& level : a.log_levels) {
    const auto eq = level.find('=');
    if (eq == std::string::npos)
      options.log_level = level;
    else
      options.node_log_levels[level.substr(0, eq)] = level.substr(eq + 1);
  }
  static const std::vector<std::string> levels = {"trace", "debug", "info", "warn", "error", "off"};
  const auto check_level = [&](const std::string& lv) {
    if (std::find(levels.begin(), levels.end(), lv) == levels.end())
      throw InputError("--log-level: '" + lv +
                       "' is not a level; expected one of trace, debug, info, warn, error, off");
  };
  check_level(options.log_level);
  for (const auto& [node, lv] : options.node_log_levels) {
    check_level(lv);
    bool found = false;
    for (const auto& n : l.graph.spec.nodes) found = found || n.name == node;
    if (!found) throw InputError("--log-level: graph has no node '" + node + "'");
  }
  return options;
}

/// Writes run.json and summary.json into the output folder; a file that cannot be written makes
/// the logs incomplete (printed only when no log problem was reported before: one report).
void write_run_files(const fs::path& out, RunResult& result, const GraphSpec& spec, std::string& human) {
  const auto write = [&](const fs::path& file, const std::string& text) {
    if (std::string error = write_whole_file(file, text); !error.empty()) {
      if (result.logs.errors.empty()) std::cerr << "[error] [logs] " << error << "\n";
      result.logs.incomplete = true;
      result.logs.errors.push_back(std::move(error));
    }
  };
  write(out / "run.json", run_result_to_json(result, spec.name));
  human.clear();
  write(out / "summary.json", run_summary_to_json(result, spec, &human));
}

/// The exit code (docs/reliability.md): a signal's 128 + N, else 1 for a failed run, else 3 for
/// a run whose logs are incomplete, else 0.
int run_exit_code(const RunResult& result, int signal_number) {
  if (signal_number != 0) return 128 + signal_number;
  if (!result.success) return 1;
  return result.logs.incomplete ? 3 : 0;
}

void print_run_result(const RunResult& result, int signal_number) {
  std::cerr << (result.success  ? "run finished: "
                : signal_number ? "run stopped: "
                                : "run FAILED: ")
            << result.stop_reason << " (sim " << result.sim_time_s << " s, wall " << result.wall_time_s << " s)\n";
  if (result.real_time)
    for (const NodeStats& n : result.nodes)
      std::cerr << "  " << n.name << ": " << n.steps << " steps, " << n.overruns << " overruns, worst latency "
                << n.worst_latency_s * 1e3 << " ms\n";
  for (const FaultRecord& f : result.faults)
    std::cerr << "  injected fault: " << f.spec.str()
              << (f.fired_at_s ? ", acted from t = " + format_fixed(*f.fired_at_s, 3) + " s (" +
                                     std::to_string(f.affected) + "x)"
                               : std::string(", never acted"))
              << "\n";
  const LogReport& logs = result.logs;
  if (logs.incomplete)
    std::cerr << "logs INCOMPLETE: " << logs.errors.size() << " problem(s), "
              << logs.rows_write_failed + logs.rows_buffer_full << " recorded row(s) lost (run.json \"logs\")\n";
}

int run(const RunArgs& a) {
  StopSignals signals;  // from the start: a signal while loading stops the run at its start
  Loaded l = load(a.graph);
  const RunOptions options = run_options(a, l);
  const GraphSpec spec = l.graph.spec;
  RunResult result;
  {
    Runtime runtime(std::move(l.graph), *l.loader, options);
    signals.attach(&runtime);
    result = runtime.run();
    signals.attach(nullptr);
  }
  if (!a.summary.empty()) {
    if (std::string error = write_whole_file(a.summary, run_result_to_json(result, spec.name)); !error.empty())
      throw InputError("--summary: " + error);
  }
  std::string human;
  if (!a.out.empty())
    write_run_files(a.out, result, spec, human);
  else
    run_summary_to_json(result, spec, &human);
  if (!spec.summary.empty()) std::cerr << "summary (" << spec.name << "):\n" << human;
  print_run_result(result, signals.received());
  return run_exit_code(result, signals.received());
}

struct CheckArgs {
  GraphOptions graph;
  bool real_time = false;
};

int check(const CheckArgs& a) {
  Loaded l = load(a.graph);
  // A dry run of configuration: every node's own input errors are found here, not at `run`.
  // Deployed processes run in real time, so a deployed graph is configured for it.
  RunOptions dry;
  dry.log_level = "warn";
  dry.real_time = a.real_time || l.graph.spec.deploy.has_value();
  configure_dry_run(l.graph, *l.loader, dry);
  if (const std::vector<std::string> problems = check_deploy_security(l.graph); !problems.empty()) {
    std::string message = l.graph.spec.file.string() + ": deploy 'security' (" +
                          l.graph.spec.deploy->security->where.str() + ") is not usable:";
    for (const std::string& p : problems) message += "\n  " + p;
    throw InputError(message);
  }
  std::cout << "graph '" << l.graph.spec.name << "' is valid: " << l.graph.nodes.size() << " nodes, "
            << l.graph.spec.connections.size() << " connections\n";
  if (l.graph.spec.deploy) std::cout << deployment_text(l.graph);
  return 0;
}

struct DeployTopicsArgs {
  GraphOptions graph;
  bool json = false;
};

/// What scripts/osprey-dev certs derives the permissions from: per process, the topics it writes
/// and reads. Lines "domain D", "vehicle V", "protection P", "process P", "publish T", "subscribe T".
int deploy_topics_command(const DeployTopicsArgs& a) {
  Loaded l = load(a.graph);
  if (!l.graph.spec.deploy) throw InputError(a.graph.graph + ": deploy-topics needs a graph with a 'deploy:' section");
  const DeploySpec& d = *l.graph.spec.deploy;
  const std::string protection = d.security ? d.security->protection : "encrypt";
  const std::vector<ProcessTopics> topics = deploy_topics(l.graph);
  if (a.json) {
    nlohmann::ordered_json j;
    j["graph"] = l.graph.spec.name;
    j["domain"] = d.domain;
    j["vehicle_id"] = d.vehicle_id;
    j["protection"] = protection;
    for (const ProcessTopics& p : topics)
      j["processes"].push_back({{"name", p.process}, {"publish", p.publish}, {"subscribe", p.subscribe}});
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "domain " << d.domain << "\nvehicle " << d.vehicle_id << "\nprotection " << protection << "\n";
  for (const ProcessTopics& p : topics) {
    std::cout << "process " << p.process << "\n";
    for (const std::string& t : p.publish) std::cout << "publish " << t << "\n";
    for (const std::string& t : p.subscribe) std::cout << "subscribe " << t << "\n";
  }
  return 0;
}

}  // namespace

void add_run_commands(CLI::App& app, Action& selected) {
  static RunArgs run_args;
  CLI::App* run_cmd = add_command(app, "run", "Run a graph", selected, [] { return run(run_args); });
  add_graph_options(*run_cmd, run_args.graph);
  run_cmd->add_option("--duration", run_args.duration, "Run length in seconds (overrides the graph's)")
      ->check(seconds_option(limits::kMaxRunSeconds));
  run_cmd->add_option("--out", run_args.out, "Output folder: recorded log, osprey.log, run.json");
  run_cmd->add_option("--summary", run_args.summary, "Write the run summary JSON here");
  run_cmd->add_flag("--real-time", run_args.real_time, "Run on the real-time clock (default: sim time, lockstep)");
  run_cmd->add_option("--log-level", run_args.log_levels, "LEVEL for all nodes, or NODE=LEVEL (repeatable)");
  run_cmd->add_option("--process", run_args.process, "Run only this process of the graph's 'deploy:' (docs/dds.md)");
  run_cmd
      ->add_option("--dds-config", run_args.dds_config,
                   "DDS network config for --process (configs/dds/); default loopback")
      ->check(CLI::ExistingFile);

  static CheckArgs check_args;
  CLI::App* check_cmd = add_command(app, "check", "Validate a graph and configure its nodes without running it",
                                    selected, [] { return check(check_args); });
  add_graph_options(*check_cmd, check_args.graph);
  check_cmd->add_flag("--real-time", check_args.real_time,
                      "Configure for the real-time clock (as `run --real-time`; implied by a 'deploy:' section)");

  static DeployTopicsArgs topics_args;
  CLI::App* topics_cmd = add_command(
      app, "deploy-topics", "Per process of a deployment, the DDS topics it writes and reads (its permissions)",
      selected, [] { return deploy_topics_command(topics_args); });
  add_graph_options(*topics_cmd, topics_args.graph);
  topics_cmd->add_flag("--json", topics_args.json, "Print JSON");

  CLI::App* graph_cmd = app.add_subcommand("graph", "Graph tools");
  graph_cmd->require_subcommand(1);
  static GraphOptions dot_args;
  CLI::App* dot_cmd = add_command(*graph_cmd, "dot", "Print the graph in Graphviz dot", selected, [] {
    Loaded l = load(dot_args);
    std::cout << graph_to_dot(l.graph);
    return 0;
  });
  add_graph_options(*dot_cmd, dot_args);
}

}  // namespace osprey::cli
