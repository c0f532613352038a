// YAML graphs: parse (with includes, --set overrides and ${ENV}), then validate strictly against
// the plugins' descriptors before anything is created. Format: docs/graphs.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <list>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "osprey/context.hpp"
#include "osprey/core/faults.hpp"
#include "osprey/dds/qos_spec.hpp"
#include "osprey/descriptor.hpp"
#include "osprey/time.hpp"
#include "osprey/value.hpp"

namespace osprey {

class PluginLoader;
struct LoadedPlugin;

struct NodeSpec {
  std::string name;
  std::string plugin;
  std::optional<double> rate_hz;
  std::string log_level;  ///< empty = the run's default
  Value params = Value::make_map();
  SourceLocation where, plugin_where, rate_where, log_level_where;
};

struct PortRef {
  std::string node;
  std::string port;
  std::string str() const { return node + "." + port; }
};

struct ConnectionSpec {
  PortRef from, to;
  std::size_t depth = 1;  ///< queue depth of the reading input
  /// DDS QoS when the connection crosses processes (`qos:`; docs/dds.md). Default: reliable,
  /// history = depth, volatile, no deadline or lifespan.
  dds::QosSpec qos;
  SourceLocation where, from_where, to_where;
};

/// `deploy:` — which process runs which node (docs/dds.md). Connections between processes become
/// DDS topics osprey/<graph>/<vehicle_id>/<node>/<port>.
struct DeploySpec {
  std::uint32_t domain = 0;  ///< DDS domain id, 0..230
  std::string vehicle_id = "vehicle";
  /// Process name -> its nodes, in file order.
  std::vector<std::pair<std::string, std::vector<std::pair<std::string, SourceLocation>>>> processes;
  /// `clock: PROCESS`: the process whose executor clock the others adopt (from its heartbeats)
  /// before they start stepping, so that message times mean the same in every process. Empty:
  /// each process counts from its own start.
  std::string clock;
  /// `failsafe:` liveliness between the processes (docs/dds.md). Every deployed process sends a
  /// heartbeat every `heartbeat_period_s` and reports a peer lost after `timeout_s` without one.
  struct Failsafe {
    double timeout_s = 1.0;
    std::string action = "hold";  ///< hold | land: what `node` does on loss
    double heartbeat_period_s = 0.1;
    std::string node;  ///< the on-board failsafe node: gets timeout_s, action; its `link` input the peers' heartbeats
    std::optional<PortRef> command;  ///< input fed by `osprey mission resume` (msg::MissionCommand kResume)
    /// More inputs (msg::Scalar) fed with the other processes' heartbeats, in whichever process
    /// their node runs (e.g. the ground's mission.link); their nodes get `link_timeout_s`.
    std::vector<PortRef> link_inputs;
    SourceLocation where;
  };
  Failsafe failsafe;
  /// `security: {dir: PATH, protection: encrypt|sign}` (docs/security.md): DDS Security on every
  /// participant of the deployment. Process P authenticates as identity P of `dir` (its
  /// certificate, key and permissions) under the directory's CAs and governance.
  struct Security {
    std::filesystem::path dir;           ///< absolute (relative paths resolve against the graph file)
    std::string protection = "encrypt";  ///< encrypt | sign: discovery and data, as the governance says
    SourceLocation where;
  };
  std::optional<Security> security;
  SourceLocation where;
};

struct GraphSpec {
  std::filesystem::path file;  ///< the top-level file
  std::string name;
  std::uint64_t seed = 0;
  std::optional<double> duration_s;
  std::vector<std::filesystem::path> plugin_path;  ///< absolute
  std::vector<NodeSpec> nodes;
  std::vector<ConnectionSpec> connections;
  bool record_all = false;
  std::vector<std::pair<PortRef, SourceLocation>> record;
  /// `record: {topics: ..., format: csv|mcap|both, compression: zstd|lz4|none}` (docs/recording.md).
  std::string record_format = "csv";
  std::string record_compression = "zstd";
  /// `summary:` {KEY: NODE.REPORT, ...}: what the run's summary.json shows, from Context::report
  /// (PortRef::port holds the report key). In file order.
  std::vector<std::pair<std::string, std::pair<PortRef, SourceLocation>>> summary;
  std::optional<DeploySpec> deploy;
  /// `faults:` and `--fault` (osprey/core/faults.hpp), in file order, then the command line's.
  std::vector<FaultSpec> faults;
  /// Inputs fed from outside the graph (DDS bridges of one deployed process): count as connected.
  std::vector<PortRef> external_inputs;
};

/// Parses `file` and its includes and applies `overrides` ("node.param[.sub]=value", or
/// "seed=..", "duration=..", "node.rate=..", "node.log_level=..", "faults=[...]"), then adds the
/// `--fault` texts (`fault_options`, parse_fault_options). Throws InputError.
GraphSpec parse_graph(const std::filesystem::path& file, const std::vector<std::string>& overrides = {},
                      const std::vector<std::string>& fault_options = {});

struct ResolvedNode {
  const NodeSpec* spec = nullptr;
  const LoadedPlugin* plugin = nullptr;
  Value params;  ///< validated: defaults filled in, paths absolute, nested plugins resolved
  double rate_hz = 0.0;
  Time period = 0;  ///< ns, rounded; release k is at release_time(k), which does not drift
  Time release_time(std::uint64_t k) const { return static_cast<Time>(static_cast<double>(k) * (1e9 / rate_hz) + 0.5); }
  int order = 0;  ///< position in the step order
};

/// One connection between two processes of a deployment: a DDS topic.
struct Bridge {
  ConnectionSpec connection;
  std::string type;   ///< message type name
  std::string topic;  ///< osprey/<graph>/<vehicle_id>/<node>/<port>
  std::string from_process, to_process;
};

struct ValidatedGraph {
  GraphSpec spec;
  std::vector<ResolvedNode> nodes;                ///< in declaration order
  std::vector<int> step_order;                    ///< node indices in the documented step order
  std::vector<PortRef> recorded;                  ///< outputs to record
  std::map<std::string, std::string> process_of;  ///< node -> process (with `deploy:` only)
  std::vector<Bridge> bridges;                    ///< connections between processes, in file order
};

/// The DDS topics one process of a deployment writes and reads: its bridges' topics, the
/// heartbeats, and the resume command if it runs deploy.failsafe.command's node (docs/security.md).
struct ProcessTopics {
  std::string process;
  std::vector<std::string> publish, subscribe;
};
/// Every process's topics, in deploy order (empty without `deploy:`).
std::vector<ProcessTopics> deploy_topics(const ValidatedGraph& g);

/// With `deploy.security`: every process's security files checked against the graph
/// (dds::check_identity); one message per problem, naming the file. Empty if all is well.
std::vector<std::string> check_deploy_security(const ValidatedGraph& g);

/// Validates every node, parameter and connection; collects all errors and throws one
/// InputError listing them (each "file:line:column: what was wrong; what was expected").
ValidatedGraph validate_graph(GraphSpec spec, PluginLoader& loader);

/// Validates `value` against `schema`, filling defaults, resolving paths and nested plugins.
/// Appends messages to `errors`; `owner` names the object ("node 'x'", "x.solver").
Value validate_params(const Value& value, const std::vector<ParamSpec>& schema, const std::string& owner,
                      const SourceLocation& owner_where, PluginLoader& loader, std::vector<std::string>& errors);

/// A PluginFactory::create_raw for hosts: validates `spec` ({plugin: NAME, params: {...}}) against
/// the plugin's schema (filling defaults; already-validated specs pass unchanged), creates the
/// object, and keeps the validated params in `store` (stable addresses; the caller locks).
/// Throws InputError listing every problem.
RawPluginObject create_validated_plugin(PluginLoader& loader, const Value& spec, std::string_view interface_name,
                                        std::uint32_t interface_version, std::list<Value>& store);

/// The part of a deployed graph that process `process` runs: its nodes, the connections between
/// them, its records and summary entries; inputs fed by bridges listed in external_inputs.
/// Throws InputError if the graph has no `deploy:` or no such process.
GraphSpec process_spec(const ValidatedGraph& graph, const std::string& process);

/// The processes that `node` exchanges messages with over DDS (the other ends of the bridges to
/// and from it), sorted and unique; empty when none does.
std::vector<std::string> bridge_peers(const ValidatedGraph& graph, const std::string& node);

/// Graphviz text of nodes, ports and connections.
std::string graph_to_dot(const ValidatedGraph& graph);

}  // namespace osprey
