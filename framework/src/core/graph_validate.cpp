// validate_graph: a parsed graph against the plugins' descriptors, before anything is created.
// One step per section (nodes, connections, deploy, required inputs, records, summary); every
// step records its errors, and all of them are thrown together.
#include <algorithm>
#include <cmath>
#include <queue>
#include <set>

#include "graph_validation.hpp"
#include "osprey/core/plugin_loader.hpp"
#include "osprey/core/text.hpp"

namespace osprey {
namespace graph_detail {

const PortSpec* Validation::port_of(const PortRef& ref, PortDirection dir, const SourceLocation& where, int& node_index,
                                    const std::string& role) {
  auto it = index.find(ref.node);
  if (it == index.end()) {
    errors.push_back(where.str() + ": unknown node '" + ref.node + "' in '" + ref.str() + "'" +
                     text::did_you_mean(ref.node, node_names));
    return nullptr;
  }
  node_index = it->second;
  const ResolvedNode& r = g.nodes[static_cast<std::size_t>(node_index)];
  if (!r.plugin) return nullptr;  // already reported
  const PluginDescriptor& d = *r.plugin->descriptor;
  std::vector<std::string> same_direction;
  for (const auto& p : d.ports)
    if (p.direction == dir) same_direction.push_back(p.name);
  const PortSpec* p = d.find_port(ref.port);
  const char* dir_name = dir == PortDirection::Output ? "output" : "input";
  if (!p) {
    errors.push_back(where.str() + ": node '" + ref.node + "' (plugin '" + d.name + "') has no " + dir_name +
                     " port '" + ref.port + "'" + text::did_you_mean(ref.port, same_direction) + "; its " + dir_name +
                     "s are " + text::quoted_list(same_direction));
    return nullptr;
  }
  if (p->direction != dir) {
    errors.push_back(where.str() + ": '" + ref.str() + "' is an " +
                     (dir == PortDirection::Output ? std::string("input") : std::string("output")) + " port, but " +
                     role + " must be an " + dir_name +
                     (same_direction.empty() ? ""
                                             : "; " + std::string(dir_name) + "s of '" + ref.node + "' are " +
                                                   text::quoted_list(same_direction)));
    return nullptr;
  }
  return p;
}

namespace {

/// Unique names; every node resolved to a node plugin, with a rate, a log level and valid params.
void validate_nodes(Validation& v) {
  for (const NodeSpec& n : v.g.spec.nodes) {
    if (v.index.count(n.name)) {
      v.errors.push_back(n.where.str() + ": duplicate node name '" + n.name + "' (first defined at " +
                         v.g.spec.nodes[static_cast<std::size_t>(v.index[n.name])].where.str() + ")");
      continue;
    }
    v.index[n.name] = static_cast<int>(v.g.nodes.size());
    v.node_names.push_back(n.name);
    ResolvedNode r;
    r.spec = &n;
    v.g.nodes.push_back(std::move(r));
  }
  for (ResolvedNode& r : v.g.nodes) {
    const NodeSpec& n = *r.spec;
    try {
      r.plugin = &v.loader.load(n.plugin);
    } catch (const InputError& e) {
      v.errors.push_back(n.plugin_where.str() + ": node '" + n.name + "': " + e.what());
      continue;
    }
    const PluginDescriptor& d = *r.plugin->descriptor;
    if (!is_node_family(d.family)) {
      v.errors.push_back(n.plugin_where.str() + ": plugin '" + n.plugin + "' is a " +
                         std::string(family_name(d.family)) +
                         " (an algorithm, not a graph node); give it to a component as a parameter, e.g. "
                         "solver: {plugin: " +
                         n.plugin + ", params: {...}}");
      r.plugin = nullptr;
      continue;
    }
    const double rate = n.rate_hz.value_or(d.default_rate_hz);
    if (rate <= 0) {
      v.errors.push_back(n.where.str() + ": node '" + n.name + "' needs a 'rate' in Hz (plugin '" + n.plugin +
                         "' has no default rate)");
    } else {
      r.rate_hz = rate;
      r.period = static_cast<Time>(std::llround(1e9 / rate));
      if (r.period <= 0) v.errors.push_back(n.rate_where.str() + ": rate of node '" + n.name + "' is too high");
    }
    if (!n.log_level.empty()) {
      static const std::vector<std::string> levels = {"trace", "debug", "info", "warn", "error", "off"};
      if (std::find(levels.begin(), levels.end(), n.log_level) == levels.end())
        v.errors.push_back((n.log_level_where.known() ? n.log_level_where : n.where).str() + ": node '" + n.name +
                           "' log_level '" + n.log_level + "' is not a level" +
                           text::did_you_mean(n.log_level, levels) + "; expected one of " + text::quoted_list(levels));
    }
    r.params = validate_params(n.params, d.params, "node '" + n.name + "' (plugin '" + n.plugin + "')",
                               n.params.where().known() ? n.params.where() : n.where, v.loader, v.errors);
  }
}

/// Ports exist, directions and types match, one writer per input.
void validate_connections(Validation& v) {
  v.successors.assign(v.g.nodes.size(), {});
  v.connection_types.assign(v.g.spec.connections.size(), {});
  for (const ConnectionSpec& c : v.g.spec.connections) {
    int from_index = -1, to_index = -1;
    const PortSpec* out = v.port_of(c.from, PortDirection::Output, c.from_where.known() ? c.from_where : c.where,
                                    from_index, "a connection's 'from'");
    const PortSpec* in = v.port_of(c.to, PortDirection::Input, c.to_where.known() ? c.to_where : c.where, to_index,
                                   "a connection's 'to'");
    if (!out || !in) continue;
    if (out->type != in->type) {
      v.errors.push_back(c.where.str() + ": port type mismatch: " + c.from.str() + " writes " + out->type + " but " +
                         c.to.str() + " expects " + in->type);
      continue;
    }
    const std::string key = c.to.str();
    if (auto it = v.writer_of.find(key); it != v.writer_of.end()) {
      v.errors.push_back((c.to_where.known() ? c.to_where : c.where).str() + ": input " + key +
                         " already has a writer (" + it->second->from.str() + ", connected at " +
                         it->second->where.str() + "); an input takes exactly one writer");
      continue;
    }
    v.writer_of[key] = &c;
    v.successors[static_cast<std::size_t>(from_index)].push_back(to_index);
    v.connection_types[static_cast<std::size_t>(&c - v.g.spec.connections.data())] = out->type;
  }
}

/// Every required input has a writer, or is fed from outside the graph (a DDS bridge).
void validate_required_inputs(Validation& v) {
  std::set<std::string> external;
  for (const PortRef& ref : v.g.spec.external_inputs) external.insert(ref.str());
  for (const ResolvedNode& r : v.g.nodes) {
    if (!r.plugin) continue;
    for (const PortSpec& p : r.plugin->descriptor->ports)
      if (p.direction == PortDirection::Input && p.required && !v.writer_of.count(r.spec->name + "." + p.name) &&
          !external.count(r.spec->name + "." + p.name))
        v.errors.push_back(r.spec->where.str() + ": required input '" + r.spec->name + "." + p.name + "' (" + p.type +
                           ") is not connected" + (p.doc.empty() ? "" : ": " + p.doc));
  }
}

/// Recorded outputs: every output (`record: all`) or the named ones.
void validate_records(Validation& v) {
  if (v.g.spec.record_all) {
    for (const ResolvedNode& r : v.g.nodes)
      if (r.plugin)
        for (const PortSpec& p : r.plugin->descriptor->ports)
          if (p.direction == PortDirection::Output) v.g.recorded.push_back(PortRef{r.spec->name, p.name});
    return;
  }
  for (const auto& [ref, where] : v.g.spec.record) {
    int idx = -1;
    if (v.port_of(ref, PortDirection::Output, where, idx, "a record entry")) v.g.recorded.push_back(ref);
  }
}

/// Summary entries name existing nodes and report keys their plugins declare.
void validate_summary(Validation& v) {
  for (const auto& [key, entry] : v.g.spec.summary) {
    const auto& [ref, where] = entry;
    const auto it = v.index.find(ref.node);
    if (it == v.index.end()) {
      v.errors.push_back(where.str() + ": summary '" + key + "' names unknown node '" + ref.node + "'" +
                         text::did_you_mean(ref.node, v.node_names));
      continue;
    }
    const ResolvedNode& r = v.g.nodes[static_cast<std::size_t>(it->second)];
    if (!r.plugin) continue;  // already reported
    const PluginDescriptor& d = *r.plugin->descriptor;
    if (d.find_report(ref.port)) continue;
    std::vector<std::string> reports;
    for (const ReportSpec& s : d.reports) reports.push_back(s.name);
    v.errors.push_back(where.str() + ": summary '" + key + "' names unknown report '" + ref.port + "' of node '" +
                       ref.node + "' (plugin '" + d.name + "')" + text::did_you_mean(ref.port, reports) +
                       (reports.empty() ? "; it reports nothing" : "; its reports are " + text::quoted_list(reports)));
  }
}

void throw_errors(const std::vector<std::string>& errors) {
  if (errors.empty()) return;
  std::string message = errors.size() == 1 ? errors[0] : std::to_string(errors.size()) + " errors:\n";
  if (errors.size() > 1)
    for (const auto& e : errors) message += "  " + e + "\n";
  if (!message.empty() && message.back() == '\n') message.pop_back();
  throw InputError(message);
}

/// Step order: topological over connections (writers before readers), ties and cycles broken by
/// declaration order. Within one instant this lets data flow from sensors to actuators.
void order_steps(ValidatedGraph& g, const std::vector<std::vector<int>>& successors) {
  const std::size_t n = g.nodes.size();
  std::vector<int> indegree(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (int s : successors[i])
      if (static_cast<std::size_t>(s) != i) ++indegree[static_cast<std::size_t>(s)];
  std::vector<bool> done(n, false);
  std::priority_queue<int, std::vector<int>, std::greater<>> ready;
  for (std::size_t i = 0; i < n; ++i)
    if (indegree[i] == 0) ready.push(static_cast<int>(i));
  while (g.step_order.size() < n) {
    if (ready.empty()) {  // a cycle: release its first-declared node
      for (std::size_t i = 0; i < n; ++i)
        if (!done[i]) {
          indegree[i] = 0;
          ready.push(static_cast<int>(i));
          break;
        }
    }
    const int i = ready.top();
    ready.pop();
    if (done[static_cast<std::size_t>(i)]) continue;
    done[static_cast<std::size_t>(i)] = true;
    g.nodes[static_cast<std::size_t>(i)].order = static_cast<int>(g.step_order.size());
    g.step_order.push_back(i);
    for (int s : successors[static_cast<std::size_t>(i)])
      if (!done[static_cast<std::size_t>(s)] && --indegree[static_cast<std::size_t>(s)] == 0) ready.push(s);
  }
}

}  // namespace
}  // namespace graph_detail

ValidatedGraph validate_graph(GraphSpec spec, PluginLoader& loader) {
  ValidatedGraph g;
  g.spec = std::move(spec);
  graph_detail::Validation v(g, loader);
  graph_detail::validate_nodes(v);
  graph_detail::validate_connections(v);
  graph_detail::validate_deploy(v);
  graph_detail::validate_required_inputs(v);
  graph_detail::validate_records(v);
  graph_detail::validate_summary(v);
  graph_detail::validate_faults(v);
  graph_detail::throw_errors(v.errors);
  graph_detail::order_steps(g, v.successors);
  return g;
}

}  // namespace osprey
