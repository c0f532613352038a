// The steps of validate_graph (graph.hpp), one file per section of a graph: nodes and
// connections (graph_validate.cpp), parameters (graph_params.cpp), deploy (graph_deploy.cpp).
// Every step appends its errors; validate_graph throws them together. Private to the framework.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "osprey/core/graph.hpp"

namespace osprey::graph_detail {

/// The state one validate_graph call shares between its steps.
struct Validation {
  Validation(ValidatedGraph& graph, PluginLoader& plugin_loader) : g(graph), loader(plugin_loader) {}

  ValidatedGraph& g;
  PluginLoader& loader;
  std::vector<std::string> errors;
  std::map<std::string, int> index;  ///< node name -> index into g.nodes
  std::vector<std::string> node_names;
  std::map<std::string, const ConnectionSpec*> writer_of;  ///< "node.port" of an input -> its connection
  std::vector<std::vector<int>> successors;                ///< node index -> readers of its outputs
  std::vector<std::string> connection_types;               ///< per connection; empty when it is invalid

  /// The port `ref` names, if it exists with direction `dir`; otherwise records why not (`role`
  /// says what names it, e.g. "a connection's 'from'") and returns nullptr. Sets `node_index`
  /// when the node exists.
  const PortSpec* port_of(const PortRef& ref, PortDirection dir, const SourceLocation& where, int& node_index,
                          const std::string& role);
};

/// `deploy:`: every node in exactly one process, a known clock process, the failsafe's inputs,
/// and a bridge (with an IDL type) for every connection between processes.
void validate_deploy(Validation& v);

/// `faults:`: known nodes, output ports of the port kinds (a type nan_output can poison, a rate
/// below the node's), no fault that starts after the run (graph_faults.cpp).
void validate_faults(Validation& v);

}  // namespace osprey::graph_detail
