// Deployments (graph `deploy:`, docs/dds.md): their validation step, the part of a graph that one
// process runs, and the processes a node exchanges messages with.
#include <algorithm>
#include <set>

#include "graph_validation.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/text.hpp"
#include "osprey/dds/codec.hpp"
#include "osprey/dds/security.hpp"
#include "osprey/dds/topic_name.hpp"
#include "osprey/messages/mission.hpp"
#include "osprey/messages/vector.hpp"

namespace osprey {
namespace graph_detail {
namespace {

void assign_processes(Validation& v) {
  const DeploySpec& d = *v.g.spec.deploy;
  std::map<std::string, SourceLocation> assigned_at;
  for (const auto& [process, members] : d.processes) {
    for (const auto& [node, where] : members) {
      if (!v.index.count(node)) {
        v.errors.push_back(where.str() + ": process '" + process + "' names unknown node '" + node + "'" +
                           text::did_you_mean(node, v.node_names));
      } else if (auto it = v.g.process_of.find(node); it != v.g.process_of.end()) {
        v.errors.push_back(where.str() + ": node '" + node + "' is in two processes ('" + it->second + "' at " +
                           assigned_at[node].str() + ", and '" + process + "'); a node runs in exactly one");
      } else {
        v.g.process_of[node] = process;
        assigned_at[node] = where;
      }
    }
  }
  std::vector<std::string> unassigned;
  for (const std::string& n : v.node_names)
    if (!v.g.process_of.count(n)) unassigned.push_back(n);
  if (!unassigned.empty())
    v.errors.push_back(d.where.str() + ": deploy assigns no process to node(s) " + text::quoted_list(unassigned) +
                       "; list every node under one of the processes");
  std::vector<std::string> process_names;
  for (const auto& [process, members] : d.processes) process_names.push_back(process);
  if (!d.clock.empty() && std::find(process_names.begin(), process_names.end(), d.clock) == process_names.end())
    v.errors.push_back(d.where.str() + ": deploy 'clock' names unknown process '" + d.clock + "'" +
                       text::did_you_mean(d.clock, process_names));
}

/// The inputs the deployment feeds itself: heartbeats (msg::Scalar), resume commands (msg::MissionCommand).
void check_failsafe_inputs(Validation& v) {
  const DeploySpec& d = *v.g.spec.deploy;
  const auto scalar_input = [&](const PortRef& ref, const std::string& role) {
    if (!v.index.count(ref.node)) {
      v.errors.push_back(d.failsafe.where.str() + ": deploy failsafe " + role + " names unknown node '" + ref.node +
                         "'" + text::did_you_mean(ref.node, v.node_names));
      return;
    }
    int node_index = -1;
    const PortSpec* p = v.port_of(ref, PortDirection::Input, d.failsafe.where, node_index, "deploy failsafe " + role);
    const std::string_view type = role == "'command'" ? msg::MissionCommand::kTypeName : msg::Scalar::kTypeName;
    if (p && p->type != type)
      v.errors.push_back(d.failsafe.where.str() + ": deploy failsafe " + role + " " + ref.str() + " takes " + p->type +
                         "; it must be an input of type " + std::string(type));
  };
  if (!d.failsafe.node.empty()) scalar_input(PortRef{d.failsafe.node, "link"}, "'node'");
  if (d.failsafe.command) scalar_input(*d.failsafe.command, "'command'");
  for (const PortRef& r : d.failsafe.link_inputs) scalar_input(r, "'link_inputs'");
}

/// Every connection between processes carries a type with an IDL type (docs/dds.md).
void add_bridges(Validation& v) {
  const DeploySpec& d = *v.g.spec.deploy;
  for (std::size_t i = 0; i < v.g.spec.connections.size(); ++i) {
    const ConnectionSpec& c = v.g.spec.connections[i];
    auto from = v.g.process_of.find(c.from.node), to = v.g.process_of.find(c.to.node);
    if (from == v.g.process_of.end() || to == v.g.process_of.end() || from->second == to->second) continue;
    const std::string& type = v.connection_types[i];
    if (type.empty()) continue;  // already reported
    if (!dds::find_codec(type)) {
      v.errors.push_back(c.where.str() + ": connection " + c.from.str() + " -> " + c.to.str() +
                         " crosses processes ('" + from->second + "' -> '" + to->second + "') but its message type " +
                         type +
                         " has no IDL type, so it cannot go over DDS; keep both nodes in one process or add an IDL "
                         "type (interfaces/idl/osprey/, docs/dds.md)");
      continue;
    }
    v.g.bridges.push_back(Bridge{c, type, dds::connection_topic(v.g.spec.name, d.vehicle_id, c.from.node, c.from.port),
                                 from->second, to->second});
  }
}

}  // namespace

void validate_deploy(Validation& v) {
  if (!v.g.spec.deploy) return;
  assign_processes(v);
  check_failsafe_inputs(v);
  add_bridges(v);
}

}  // namespace graph_detail

std::vector<std::string> bridge_peers(const ValidatedGraph& g, const std::string& node) {
  std::set<std::string> peers;
  for (const Bridge& b : g.bridges) {
    if (b.connection.from.node == node) peers.insert(b.to_process);
    if (b.connection.to.node == node) peers.insert(b.from_process);
  }
  return {peers.begin(), peers.end()};
}

std::vector<ProcessTopics> deploy_topics(const ValidatedGraph& g) {
  std::vector<ProcessTopics> out;
  if (!g.spec.deploy) return out;
  const DeploySpec& d = *g.spec.deploy;
  const std::string command = dds::mission_command_topic(g.spec.name, d.vehicle_id);
  std::set<std::string> every;
  for (const auto& [process, members] : d.processes) every.insert(dds::link_topic(g.spec.name, d.vehicle_id, process));
  if (d.failsafe.command) every.insert(command);
  for (const Bridge& b : g.bridges) every.insert(b.topic);
  for (const auto& [process, members] : d.processes) {
    // A process's heartbeats go on its own topic, which no other process may write.
    std::set<std::string> publish = {dds::link_topic(g.spec.name, d.vehicle_id, process)};
    for (const Bridge& b : g.bridges)
      if (b.from_process == process) publish.insert(b.topic);
    // The resume command comes from the operator of the process that runs its node, under that
    // process's identity (osprey mission resume --identity DIR/PROCESS).
    if (d.failsafe.command) {
      auto it = g.process_of.find(d.failsafe.command->node);
      if (it != g.process_of.end() && it->second == process) publish.insert(command);
    }
    // Reading is allowed for every topic of the deployment (osprey echo --identity DIR/PROCESS).
    out.push_back(ProcessTopics{process, {publish.begin(), publish.end()}, {every.begin(), every.end()}});
  }
  return out;
}

std::vector<std::string> check_deploy_security(const ValidatedGraph& g) {
  if (!g.spec.deploy || !g.spec.deploy->security) return {};
  const DeploySpec& d = *g.spec.deploy;
  const std::vector<ProcessTopics> topics = deploy_topics(g);
  std::vector<std::string> problems;
  for (const ProcessTopics& p : topics) {
    dds::IdentityNeeds needs;
    needs.domain = d.domain;
    needs.protection = d.security->protection;
    needs.publish = p.publish;
    needs.subscribe = p.subscribe;
    for (const ProcessTopics& other : topics)
      for (const std::string& t : other.publish)
        if (std::find(p.publish.begin(), p.publish.end(), t) == p.publish.end()) needs.not_publish.push_back(t);
    for (std::string& problem : dds::check_identity(dds::identity_files(d.security->dir, p.process), needs))
      problems.push_back("process '" + p.process + "': " + std::move(problem));
  }
  return problems;
}

GraphSpec process_spec(const ValidatedGraph& g, const std::string& process) {
  if (!g.spec.deploy) throw InputError(g.spec.file.string() + ": --process needs a 'deploy:' section in the graph");
  std::vector<std::string> names;
  for (const auto& [name, nodes] : g.spec.deploy->processes) names.push_back(name);
  if (std::find(names.begin(), names.end(), process) == names.end())
    throw InputError(g.spec.file.string() + ": the deployment has no process '" + process + "'" +
                     text::did_you_mean(process, names) + "; its processes are " + text::quoted_list(names));
  const auto local = [&](const std::string& node) {
    auto it = g.process_of.find(node);
    return it != g.process_of.end() && it->second == process;
  };
  GraphSpec s = g.spec;
  std::erase_if(s.nodes, [&](const NodeSpec& n) { return !local(n.name); });
  std::erase_if(s.connections, [&](const ConnectionSpec& c) { return !local(c.from.node) || !local(c.to.node); });
  std::erase_if(s.record, [&](const auto& r) { return !local(r.first.node); });
  std::erase_if(s.summary, [&](const auto& e) { return !local(e.second.first.node); });
  std::erase_if(s.faults, [&](const FaultSpec& f) { return !local(f.node); });
  for (const Bridge& b : g.bridges)
    if (b.to_process == process) s.external_inputs.push_back(b.connection.to);
  // The process's own deploy section names only its nodes, so that validation passes.
  for (auto& [name, nodes] : s.deploy->processes)
    if (name != process) nodes.clear();
  if (!local(s.deploy->failsafe.node)) s.deploy->failsafe.node.clear();
  if (s.deploy->failsafe.command && !local(s.deploy->failsafe.command->node)) s.deploy->failsafe.command.reset();
  std::erase_if(s.deploy->failsafe.link_inputs, [&](const PortRef& r) { return !local(r.node); });
  return s;
}

}  // namespace osprey
