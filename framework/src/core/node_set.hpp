// The nodes of one run: created from their plugins, checked against their descriptors,
// configured, and their ports wired as the validated graph says. Private to the framework.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "fault_injector.hpp"
#include "osprey/component.hpp"
#include "osprey/core/graph.hpp"
#include "osprey/core/runtime.hpp"
#include "osprey/plugin_ptr.hpp"
#include "run_context.hpp"

namespace osprey::run {

struct Node {
  const ResolvedNode* resolved = nullptr;
  std::unique_ptr<ContextImpl> context;
  PluginPtr<Component> component;
  NodeStats stats;
  double total_step_s = 0.0;
  std::unique_ptr<NodeFaults> faults;  ///< null without injected faults (the executors skip them)
};

/// "node 'NAME' (plugin 'PLUGIN')", for messages.
std::string describe(const Node& node);

class NodeSet {
 public:
  /// Creates every node of `graph` (declaration order), checks its member ports against its
  /// descriptor and configures it (DoConfigure; nothing is activated). Throws InputError (bad
  /// input found by a plugin) or std::runtime_error (plugin failure), both naming the node.
  /// `inject_faults`: the graph's `faults:` act (a run), or not (`osprey check`'s dry run).
  NodeSet(const ValidatedGraph& graph, PluginLoader& loader, Shared& shared, const RunOptions& options,
          bool inject_faults = false);
  ~NodeSet();
  NodeSet(const NodeSet&) = delete;
  NodeSet& operator=(const NodeSet&) = delete;

  /// Connects the graph's connections (output -> input, with the input's queue depth).
  void connect(const std::vector<ConnectionSpec>& connections);

  std::vector<Node>& nodes() { return nodes_; }
  const std::vector<Node>& nodes() const { return nodes_; }
  Node& at(int index) { return nodes_[static_cast<std::size_t>(index)]; }
  /// The node the validated graph names (a name it does not know is a bug here, not bad input).
  Node& find(const std::string& name);
  /// What the injected faults did so far (one per graph.spec.faults entry when injected).
  const std::vector<FaultRecord>& fault_records() const { return fault_records_; }
  /// Ports the validated graph names (check_ports made the components match their descriptors):
  /// a missing one, or one of another type (`type` non-empty), is a broken invariant.
  InputBase& input(const PortRef& ref, std::string_view type = {});
  /// A faulted output is its PortGate's output: what readers, the recorder and bridges see.
  OutputBase& output(const PortRef& ref, std::string_view type = {});

 private:
  void add_faults(Shared& shared);

  std::vector<Node> nodes_;                 // declaration order
  std::vector<FaultRecord> fault_records_;  // never resized after construction: NodeFaults point into it
};

}  // namespace osprey::run
